#include "dexelmill/parallel_dexels.hpp"

#include "parallel_dexels_sweep.hpp"

namespace dexelmill {

void ParallelDexels::setup(const WorkpieceParams& params, double tool_radius, double tolerance, Scheme scheme) {
  field_.setup(params, tool_radius);
  radius_ = tool_radius;
  tolerance_ = tolerance;
  scheme_ = scheme;
}

// The end mill's pipeline: cut(), called rather than inlined once more.
double ParallelDexels::cut_wide(const StepContext& ctx, const ToothSweep& t, double held_chip,
                                CutReport* report) noexcept {
  return cut(ctx, t, held_chip, report);
}

double ParallelDexels::chip_before(Vec2 /*tcp*/, Vec2 /*e0*/, Vec2 e, Vec2 dir, Observer me) const noexcept {
  // As cut() decides it (the arc scheme): the boundary as this tooth saw it before its pass.
  const double boundary = field_.boundary_at(e.y, me).x_start;
  return in_material(boundary, e.x) ? (e.x - boundary) * std::abs(dir.x) : 0.0;
}

std::uint32_t ParallelDexels::remove_along_chord(const StepContext& ctx, Vec2 e0, Vec2 e1, Observer me,
                                                 std::size_t hint, double* chip_sum) noexcept {
  const Vec2 tcp0 = ctx.tcp0, tcp1 = ctx.tcp1;
  const double tol = tolerance_;
  const double x_end = field_.x_end();
  const DexelRange r = field_.range(std::min(e0.y, e1.y) - tol, std::max(e0.y, e1.y) + tol, &hint);
  const double path_length = norm(e1 - e0);
  const double tol_mu = path_length > 0.0 ? tol / path_length : 0.0;
  std::uint32_t count = 0;
  for (std::size_t i = r.begin; i < r.end; ++i) {
    if (field_.empty(i)) continue;
    const double yi = field_.y(i);
    const double xb = field_.x_start(i);
    const LineIntersection hit = intersect_lines({xb, yi}, {x_end, yi}, e0, e1, tol);  // Eq. (4)
    if (hit.kind == LineIntersection::Kind::parallel) continue;
    if (hit.mu < -tol_mu || hit.mu > 1.0 + tol_mu) continue;  // Eq. (5), path side
    const double cx = xb + hit.lambda * (x_end - xb);
    if (cx <= xb + tol) continue;  // lambda < 0: the edge is in front of the material
    // lambda > 1 (beyond the dexel's end) removes the rest of the dexel.
    const double mu = std::clamp(hit.mu, 0.0, 1.0);
    const Vec2 c{cx, yi};
    const Vec2 radial = c - tcp1;
    const double rn = norm(radial);
    if (rn > 0.0) *chip_sum += std::abs(radial.x * (std::min(cx, x_end) - xb)) / rn;  // Eq. (6)
    field_.cut(i, cx, tcp0.y + mu * (tcp1.y - tcp0.y), ctx.drift, me);
    ++count;
  }
  return count;
}

std::uint32_t ParallelDexels::remove_along_arc_wide(const StepContext& ctx, double phi0, Observer me) noexcept {
  // Steps that turn the spindle by pi / 2 or more: pieces between the apexes (edge_sweep.hpp).
  const double tol = tolerance_;
  return edge::for_each_wide_piece(ctx, phi0, radius_, 0, [&](const edge::Piece& p, double pa, double pb, double mid) {
    const DexelRange r = field_.range(std::min(p.va, p.vb) - tol, std::max(p.va, p.vb) + tol);
    std::uint32_t count = 0;
    for (std::size_t i = r.begin; i < r.end; ++i) {
      if (field_.empty(i)) continue;
      edge::Crossing c;
      if (!edge::wide_crossing(ctx, p, pa, pb, mid, phi0, field_.y(i), radius_, 0, &c)) continue;
      const double cx = c.centre.x + radius_ * c.cu;
      if (cx <= field_.x_start(i) + tol) continue;
      field_.cut(i, cx, c.centre.y, ctx.drift, me);
      ++count;
    }
    return count;
  });
}

}  // namespace dexelmill
