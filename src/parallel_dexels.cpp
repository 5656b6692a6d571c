#include "dexelmill/parallel_dexels.hpp"

#include "parallel_dexels_sweep.hpp"

namespace dexelmill {

namespace {
constexpr double kTwoPi = 2.0 * kPi;
}  // namespace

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
  // Steps that turn the spindle by pi / 2 or more: split at every phi = pi/2 + k pi.
  const double tol = tolerance_;
  const double radius = radius_;
  const Vec2 tcp0 = ctx.tcp0, dT = ctx.dT;
  const double dphi = ctx.dphi;
  const int iterations = dT.y != 0.0 ? 2 : 1;
  const double a0 = phi0 - kTwoPi * std::floor((phi0 + kPi) / kTwoPi);  // [-pi, pi)
  const double a1 = a0 + dphi;
  double split = 0.5 * kPi + kPi * (std::floor((a0 - 0.5 * kPi) / kPi) + 1.0);
  std::uint32_t count = 0;
  for (double pa = a0; pa < a1; split += kPi) {
    const double pb = std::min(split, a1);
    const double sa = (pa - a0) / dphi;
    const double sb = (pb - a0) / dphi;
    const double ya = tcp0.y + sa * dT.y + radius * std::sin(pa);
    const double yb = tcp0.y + sb * dT.y + radius * std::sin(pb);
    const double mid = 0.5 * (pa + pb);
    const bool front = std::cos(mid) >= 0.0;
    const double dy_piece = yb - ya;
    const DexelRange r = field_.range(std::min(ya, yb) - tol, std::max(ya, yb) + tol);
    for (std::size_t i = r.begin; i < r.end; ++i) {
      if (field_.empty(i)) continue;
      const double yi = field_.y(i);
      double s = std::abs(dy_piece) > 0.0 ? sa + (yi - ya) / dy_piece * (sb - sa) : sa;
      s = std::clamp(s, sa, sb);
      double phi = pa;
      bool reachable = true;
      for (int it = 0; it < iterations; ++it) {
        const double q = (yi - (tcp0.y + s * dT.y)) / radius;
        if (std::abs(q) > 1.0 + 1e-12) {
          reachable = false;
          break;
        }
        phi = std::asin(std::clamp(q, -1.0, 1.0));
        if (!front) phi = kPi - phi;
        phi += kTwoPi * std::round((mid - phi) / kTwoPi);
        phi = std::clamp(phi, pa, pb);
        s = (phi - a0) / dphi;
      }
      if (!reachable) continue;
      const double cx = tcp0.x + s * dT.x + radius * std::cos(phi);
      if (cx <= field_.x_start(i) + tol) continue;
      field_.cut(i, cx, tcp0.y + s * dT.y, ctx.drift, me);
      ++count;
    }
    pa = pb;
  }
  return count;
}

}  // namespace dexelmill
