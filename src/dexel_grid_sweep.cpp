// The general workpiece's kernels (DexelGrid::cut and chip_before), tooth by tooth:
//  1. removal: where the tip crosses a line of either family, the material of that line between
//     the crossing and the foot of the perpendicular from the tool centre is removed. The tooth
//     is a blade from the centre to the tip; once its tip has crossed a line it sweeps the chord
//     of the tool circle on that line from the crossing towards the foot, and before it leaves the
//     line again it sweeps the other half from the foot to the second crossing. Each crossing
//     therefore takes its half of the chord; in a steady cut the material in the disc is the thin
//     layer at the tip, which this takes exactly when the tip passes it.
//  2. chip: along the blade, from the tip to the surface the teeth before it left, measured in the
//     family whose lines are closer to the blade's direction (|dir.x| >= |dir.y|: the lines along
//     x), on the next line ahead of the tip (not yet crossed in this pass), whose recorded surface
//     is evaluated at the tip's lateral position.
#include <algorithm>
#include <cmath>

#include "dexelmill/dexel_grid.hpp"
#include "dexelmill/status.hpp"
#include "edge_sweep.hpp"
#include "fast_math.hpp"

namespace dexelmill {

namespace {
constexpr double kTwoPi = 2.0 * kPi;
using edge::across;
using edge::along;
// The linear chip is taken from a recorded arc whose cut's centre (at this tooth's angle) lies
// within this fraction of the radius: one feed per tooth (or several, for a tooth after missing
// ones) is far below it, an earlier pass elsewhere far above.
constexpr double kLinearChipReach = 0.25;
// Components in a family's coordinates (edge::along, edge::across): (along, across) = (x, y) for
// family 0, (y, x) for 1: a family's lines are edge_sweep.hpp's axis f.
}  // namespace

bool DexelGrid::cut_at_crossing(int f, int k, Vec2 t, double q, double cu, double side, Vec2 drift,
                                Observer me) noexcept {
  const double vk = family(f).v(k);
  const double radius = radius_;
  const double tu = along(t, f), tv = across(t, f);
  const double uc = tu + radius * cu;
  // Slope of the trochoid against the circle at the crossing: the tip moves along
  // drift + R (-sin phi, cos phi); the circle's tangent is the second term alone.
  const Vec2 dir = f == 0 ? Vec2{cu, q} : Vec2{q, cu};
  const Vec2 tangent{-dir.y, dir.x};
  const Vec2 motion = drift + radius * tangent;
  const double cv_t = across(tangent, f), mv = across(motion, f);
  const double slope = (std::abs(cv_t) > 0.05 && std::abs(mv) > 0.05 * radius)
                           ? along(motion, f) / mv - along(tangent, f) / cv_t
                           : 0.0;
  const GridBound arc{uc, tu - slope * vk, slope, side, tv, tu, along(drift, f), across(drift, f)};
  const GridBound foot = GridBound::straight(tu, vk, 0.0);
  // The crossing that ends a sweep of the chord (this tooth crossed the line less than half a
  // turn ago, entering it) takes everything between the two crossings: the blade has passed
  // over all of it while the centre moved. The half-chords alone would leave a sliver as wide
  // as the centre's advance between them.
  DexelGrid::Crossing& last = last_crossing(f, k, me.tooth);
  const bool ends_sweep = me.angle - last.angle < kPi;
  double a = std::min(uc, tu), b = std::max(uc, tu);
  GridBound at_a = uc > tu ? foot : arc, at_b = uc > tu ? arc : foot;
  if (ends_sweep) {
    if (last.bound.u < a) {
      a = last.bound.u;
      at_a = last.bound;
    }
    if (last.bound.u > b) {
      b = last.bound.u;
      at_b = last.bound;
    }
  }
  last.bound = arc;
  last.angle = me.angle;
  bool overflow = false;
  const bool cut = remove(f, k, a, b, at_a, at_b, me, &overflow);
  if (overflow) overflow_ = true;
  return cut;
}

// Steps of a quarter turn or more (several apexes): edge_sweep.hpp's wide pieces.
std::uint32_t DexelGrid::remove_crossings_wide(const StepContext& ctx, int f, double phi0, Observer me) noexcept {
  const Family& fam = family(f);
  const Vec2 drift = ctx.inv_dphi * ctx.dT;  // m/rad, the centre's motion per radian of spindle turn
  return edge::for_each_wide_piece(ctx, phi0, radius_, f, [&](const edge::Piece& p, double pa, double pb, double mid) {
    const double lo = std::min(p.va, p.vb), hi = std::max(p.va, p.vb);
    const int k0 = std::max(0, line_ceil((lo - fam.v0) * fam.inv_dv - 0.5));
    const int k1 = std::min(fam.lines - 1, line_floor((hi - fam.v0) * fam.inv_dv - 0.5));
    std::uint32_t count = 0;
    for (int k = k0; k <= k1; ++k) {
      edge::Crossing c;
      if (!edge::wide_crossing(ctx, p, pa, pb, mid, phi0, fam.v(k), radius_, f, &c)) continue;
      count += cut_at_crossing(f, k, c.centre, c.q, c.cu, p.side, drift, me) ? 1u : 0u;
    }
    return count;
  });
}

std::uint32_t DexelGrid::remove_crossings(const StepContext& ctx, int f, Vec2 dir0, Vec2 dir1, double phi0,
                                          Observer me) noexcept {
  if (!(ctx.dphi < 0.5 * kPi)) return remove_crossings_wide(ctx, f, phi0, me);
  // One piece, or two split at the apex (edge_sweep.hpp); the ends' across-coordinates from the
  // step's centre and directions.
  const double t0 = across(ctx.tcp0, f), dt = across(ctx.dT, f);
  edge::Piece pieces[2];
  const int n = edge::split(ctx, dir0, dir1, t0 + radius_ * across(dir0, f), t0 + dt + radius_ * across(dir1, f),
                            radius_, f, pieces);
  std::uint32_t count = 0;
  for (int k = 0; k < n; ++k) count += remove_piece(ctx, f, pieces[k], me);
  return count;
}

std::uint32_t DexelGrid::remove_piece(const StepContext& step, int f, const edge::Piece& piece, Observer me) noexcept {
  // Local copies: the cuts below write material through pointers, which the compiler cannot tell
  // from these (it would reload them on every line).
  const StepContext ctx = step;
  const edge::Piece p = piece;
  const Family fam = family(f);
  const double radius = radius_, inv_radius = 1.0 / radius, r2 = radius * radius;
  const Vec2 tcp0 = ctx.tcp0, dT = ctx.dT;
  const double lo = std::min(p.va, p.vb), hi = std::max(p.va, p.vb);
  const int k0 = std::max(0, line_ceil((lo - fam.v0) * fam.inv_dv - 0.5));
  const int k1 = std::min(fam.lines - 1, line_floor((hi - fam.v0) * fam.inv_dv - 0.5));
  if (k1 < k0) return 0;
  const Vec2 drift = ctx.inv_dphi * dT;  // m/rad, the centre's motion per radian of spindle turn
  const bool moving = across(dT, f) != 0.0;
  std::uint32_t count = 0;
  const double slack = norm(dT) + tolerance_;  // the centre's motion in the step bounds the estimate's error
  for (int k = k0; k <= k1; ++k) {
    const double vk = fam.v(k);
    const double s = p.vb != p.va ? clamp_to(p.sa + (vk - p.va) / (p.vb - p.va) * (p.sb - p.sa), p.sa, p.sb) : p.sa;
    {
      // What the crossing can take, from the estimate s: its half-chord (and, ending a sweep,
      // back to the crossing that began it). Nothing to do on a line without material there (in a
      // steady cut, most lines the back of the tool crosses): the crossing is then not recorded
      // either, and the next one cannot end a sweep over material.
      const Vec2 t = tcp0 + s * dT;
      const double d = vk - across(t, f);
      const double w = std::sqrt(std::max(0.0, r2 - d * d));
      double lo_u = along(t, f) + std::min(0.0, p.side * w) - slack;
      double hi_u = along(t, f) + std::max(0.0, p.side * w) + slack;
      const Crossing& last = last_crossing(f, k, me.tooth);
      if (me.angle - last.angle < kPi) {
        lo_u = std::min(lo_u, last.bound.u - slack);
        hi_u = std::max(hi_u, last.bound.u + slack);
      }
      if (!material_between(f, k, lo_u, hi_u)) continue;
    }
    edge::Crossing c;
    if (!edge::crossing(ctx, p, vk, s, inv_radius, f, moving, &c)) continue;
    count += cut_at_crossing(f, k, c.centre, c.q, c.cu, p.side, drift, me) ? 1u : 0u;
  }
  return count;
}

double DexelGrid::cut(const StepContext& ctx, const ToothSweep& t, double /*held_chip*/, CutReport* report) noexcept {
  overflow_ = false;
  report->cutting += remove_crossings(ctx, 0, t.dir0, t.dir1, t.phi0, t.me) +
                     remove_crossings(ctx, 1, t.dir0, t.dir1, t.phi0, t.me);
  if (overflow_) report->flags |= flag::intervals_exhausted;
  double h = chip(ctx.tcp1, t.e0, t.e1, t.dir1, t.me, false);
  // No more than the blades before this one left (DexelGrid::Passage): the distance along the
  // blade from the tip to the circle of the last passage at this direction, within the last turn
  // and near enough for the linear theory; the margin covers a bin's width and a step's motion.
  const int b1 = passage_bin(t.dir1);
  const Passage& last = passage_[static_cast<std::size_t>(b1)];
  if (h > 0.0 && t.me.angle - last.angle < kTwoPi) {
    const Vec2 delta = ctx.tcp1 - last.centre;
    if (norm(delta) < kLinearChipReach * radius_) {
      const double across_blade = cross(delta, t.dir1);
      const double bound = dot(delta, t.dir1) + across_blade * across_blade / (2.0 * radius_) +
                           norm(ctx.dT) + 2.0 * kPi / kPassageBins * norm(ctx.inv_dphi * ctx.dT) + tolerance_;
      if (h > bound) h = std::max(0.0, bound);
    }
  }
  // This blade's passage over the step: the bins it left, from dir0's up to dir1's (the spindle
  // turns counter-clockwise in the model's frame), the centre interpolated across them. Not the
  // bin it is in: while it stays there (a step's turn below a bin's width, 2 pi / 1024) the bin
  // must still hold the blade before it, or the bound would measure this blade against itself a
  // step ago (it did: chips clipped to a micrometre, and no chatter on the general workpiece at
  // 1000 rev/min and dt 26 us, c201 of `validate control --cases 300`).
  const int b0 = passage_bin(t.dir0);
  int n = b1 - b0;
  if (n < 0) n += kPassageBins;
  if (ctx.dphi >= kTwoPi) n = kPassageBins;
  for (int i = 0; i < n; ++i) {
    int b = b0 + i;
    if (b >= kPassageBins) b -= kPassageBins;
    Passage& p = passage_[static_cast<std::size_t>(b)];
    p.centre = ctx.tcp0 + (static_cast<double>(i + 1) / n) * ctx.dT;
    p.angle = t.me.angle;
  }
  return h;
}

double DexelGrid::chip(Vec2 tcp1, Vec2 e0, Vec2 e1, Vec2 dir1, Observer me, bool ahead_as_before) const noexcept {
  const int f = std::abs(dir1.x) >= std::abs(dir1.y) ? 0 : 1;
  const DexelGrid::Family& fam = family(f);
  const double u = along(e1, f), v = across(e1, f);
  const double du = along(dir1, f), dv = across(dir1, f);
  const double kf = (v - fam.v0) * fam.inv_dv - 0.5;  // fractional line index of the tip
  const bool upwards = across(e1, f) >= across(e0, f);
  const int ahead = upwards ? line_floor(kf) + 1 : line_ceil(kf) - 1;
  // The surface between two lines is where both records put it: the line ahead (not yet crossed
  // in this pass) as it is, the line behind as it was before this tooth's pass; material at the
  // tip only where both have it, bounded by the nearer end of the two (every recorded surface
  // bounds a region the teeth have swept). A line missing (beyond the outermost) or split by this
  // pass says nothing.
  const int behind = upwards ? line_floor(kf) : line_ceil(kf);
  DexelGrid::Span sa, sb;
  const Seen a = (ahead >= 0 && ahead < fam.lines) ? material_at(f, ahead, u, v, me, ahead_as_before, &sa) : Seen::unknown;
  const Seen bh = (behind >= 0 && behind < fam.lines && behind != ahead)
                      ? material_at(f, behind, u, v, me, true, &sb)
                      : Seen::unknown;
  if (a == Seen::air || bh == Seen::air || (a == Seen::unknown && bh == Seen::unknown)) return 0.0;
  DexelGrid::Span span = a == Seen::material ? sa : sb;
  int line = a == Seen::material ? ahead : behind;
  if (a == Seen::material && bh == Seen::material) {
    if (sb.lo > span.lo) {
      span.lo = sb.lo;
      span.lo_slope = sb.lo_slope;
      span.lo_bound = sb.lo_bound;
      if (du > 0.0) line = behind;
    }
    if (sb.hi < span.hi) {
      span.hi = sb.hi;
      span.hi_slope = sb.hi_slope;
      span.hi_bound = sb.hi_bound;
      if (du <= 0.0) line = behind;
    }
  }
  // The centre a recorded arc's cut had, and the angle of its crossing seen from there (as the
  // turn from the tip's direction dir1 to it: small near the tip, its sine the cross product).
  const auto record = [&](const GridBound& b, int on_line, Vec2* centre, double* turn) {
    const double lv = fam.v(on_line);
    const Vec2 rec = f == 0 ? Vec2{b.u - b.centre_u, lv - b.centre} : Vec2{lv - b.centre, b.u - b.centre_u};
    // The recorded crossing lies on its circle: rec / R is a unit vector.
    const Vec2 rec_dir = (1.0 / radius_) * rec;
    *turn = dot(rec_dir, dir1) > 0.7 ? asin_fast(clamp_to(cross(rec_dir, dir1), -1.0, 1.0))
                                     : std::remainder(std::atan2(dir1.y, dir1.x) - std::atan2(rec.y, rec.x), kTwoPi);
    *centre = f == 0 ? Vec2{b.centre_u, b.centre} : Vec2{b.centre, b.centre_u};
  };
  const GridBound& b = du > 0.0 ? *span.lo_bound : *span.hi_bound;
  if (b.side != 0.0) {
    // The surface is an arc a tooth left: the chip is the advance of the tool centre since that
    // tooth stood at this tooth's angle, along the blade: h = (T(t) - T(t - tau)) . dir, the
    // chip of the linear theory the paper's references and the lobe solvers use (the exact
    // distance between the two circles differs from it by f^2 sin^2 / (2 R)). That earlier centre
    // is the recorded one, carried by the recorded drift from the angle of the recorded crossing
    // to this tooth's angle.
    Vec2 centre_rec{};
    double turn = 0.0;
    record(b, line, &centre_rec, &turn);
    const Vec2 drift_rec = f == 0 ? Vec2{b.drift_u, b.drift_v} : Vec2{b.drift_v, b.drift_u};
    Vec2 earlier = centre_rec + turn * drift_rec;
    // Between two records of the same earlier pass (the line ahead and the line behind, the tip's
    // angle between their crossings), the centre is interpolated between the two recorded ones
    // instead: carried from one side it errs by T'' turn^2 / 2, with the chatter's vibration in T
    // that is the numerical noise the dynamics would see (docs/paper-notes.md item 12).
    if (a == Seen::material && bh == Seen::material) {
      const GridBound& other_b = (line == ahead) ? (du > 0.0 ? *sb.lo_bound : *sb.hi_bound)
                                                 : (du > 0.0 ? *sa.lo_bound : *sa.hi_bound);
      const int other_line = line == ahead ? behind : ahead;
      if (other_b.side != 0.0 && &other_b != &b) {
        Vec2 centre_other{};
        double turn_other = 0.0;
        record(other_b, other_line, &centre_other, &turn_other);
        // The tip between the two crossings: the turns to them have opposite signs.
        // Of the same pass: the centres apart by what the centre moved between the two crossings
        // (another pass is a feed per tooth away).
        const double between = std::abs(turn - turn_other);
        if (turn * turn_other < 0.0 && norm(centre_other - centre_rec) <= 2.0 * norm(drift_rec) * between + 1e-9) {
          const double w = turn / (turn - turn_other);  // 0 at this record, 1 at the other
          earlier = centre_rec + w * (centre_other - centre_rec);
        }
      }
    }
    const Vec2 advance = tcp1 - earlier;
    // An arc of a cut far from here (an earlier pass, another slot) is not the tooth before this
    // one: its distance is measured as for any other surface, below.
    if (norm(advance) < kLinearChipReach * radius_) {
      return std::clamp(dot(advance, dir1), 0.0, radius_);
    }
  }
  // Any other surface (the outline, an arc far away): from the tip inwards along the blade
  // (-dir1) to the end of the material on the centre's side, with the surface there linearised:
  // u - t du = U + U' (-t dv).
  const double gap = du > 0.0 ? u - span.lo : span.hi - u;
  const double slope = du > 0.0 ? span.lo_slope : span.hi_slope;
  const double denom = std::abs(du) - (du > 0.0 ? 1.0 : -1.0) * slope * dv;
  const double chip = denom > 0.1 ? gap / denom : gap * std::abs(du);  // grazing: the projection
  return std::min(chip, radius_);
}

}  // namespace dexelmill
