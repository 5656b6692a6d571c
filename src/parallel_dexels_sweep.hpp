// The single field's per-step kernels (ParallelDexels::cut and its arc pieces), defined here so
// that the simulator's tooth loop (src/simulator.cpp) inlines them; src/parallel_dexels.cpp has
// the rest.
#pragma once

#include <algorithm>
#include <cmath>
#include <type_traits>

#include "dexelmill/parallel_dexels.hpp"
#include "dexelmill/status.hpp"
#include "fast_math.hpp"

namespace dexelmill {

inline double ParallelDexels::cut(const StepContext& ctx, const ToothSweep& t, double held_chip,
                                  CutReport* report) noexcept {
  const double tol = tolerance_;
  const Observer me = t.me;
  const Vec2 e0 = t.e0, e1 = t.e1, dir0 = t.dir0, dir1 = t.dir1;
  std::size_t& hint = hint_[static_cast<std::size_t>(t.tooth)];  // lower_bound of the previous edge position, e0
  double chip_sum = 0.0;
  std::uint32_t cut = 0;
  SurfacePoint before;
  if (ctx.arc && ctx.dphi < 0.5 * kPi) {
    // The usual arc step. The searches start from the previous edge's dexel index and walk over
    // the swept dexels only; they end at the new edge's index, where the material boundary is
    // taken as this tooth sees it. The removal does not change that boundary: the dexels it cuts
    // are then this tooth's own current pass, seen as they were before.
    if ((dir0.x >= 0.0) == (dir1.x >= 0.0)) {
      // One piece, on which the edge moves monotonically in y.
      const DexelRange r = field_.sweep(e0.y, e1.y, tol, &hint);
      before = field_.boundary_from(hint, e1.y, me);
      cut = arc_piece(ctx, 0.0, 1.0, e0.y, e1.y, dir0, dir1, dir0.x + dir1.x >= 0.0, me, r);
    } else {
      // The edge passes phi = +-pi/2 (dir.x changes sign), where it turns in y: two pieces, split
      // at the apex, each crossing each dexel once. The angle to the apex has sine |dir0.x|.
      const double side = dir0.y + dir1.y >= 0.0 ? 1.0 : -1.0;  // the top or the bottom
      const double sin_apex = std::min(std::abs(dir0.x), 1.0);
      const double to_apex = step_asin(sin_apex, ctx.short_asin);
      const double s_apex = std::min(to_apex * ctx.inv_dphi, 1.0);
      const double y_apex = ctx.tcp0.y + s_apex * ctx.dT.y + side * radius_;
      const Vec2 apex{0.0, side};
      const DexelRange r0 = field_.sweep(e0.y, y_apex, tol, &hint);
      const DexelRange r1 = field_.sweep(y_apex, e1.y, tol, &hint);
      before = field_.boundary_from(hint, e1.y, me);
      cut = arc_piece(ctx, 0.0, s_apex, e0.y, y_apex, dir0, apex, dir0.x >= 0.0, me, r0) +
            arc_piece(ctx, s_apex, 1.0, y_apex, e1.y, apex, dir1, dir1.x >= 0.0, me, r1);
    }
  } else {
    before = field_.boundary_at(e1.y, me, &hint);
    if (ctx.arc) {
      cut = remove_along_arc_wide(ctx, t.phi0, me);
    } else {
      cut = remove_along_chord(ctx, e0, e1, me, hint, &chip_sum);
    }
  }
  const double boundary = before.x_start;
  const bool material = in_material(boundary, e1.x);
  report->cutting += cut;

  // Adaptive resolution: the edge is in material but no dexel lost any, so the path ran between
  // two dexels. Insert one at the edge, unless one is already there (docs/paper-notes.md item 2).
  if (cut == 0 && material) {
    const std::size_t n = field_.size();
    const bool near_lower = hint > 0 && hint - 1 < n && e1.y - field_.y(hint - 1) <= tol;
    const bool near_upper = hint < n && field_.y(hint) - e1.y <= tol;
    if (!near_lower && !near_upper) {
      if (!field_.insert(e1.y, {e1.x, ctx.tcp1.y, ctx.drift}, before, me)) {
        report->flags |= flag::capacity_reached;
      }
    }
  }

  if (scheme_ == Scheme::paper) {
    // Eq. (6) as a mean over the cutting dexels; a step that cut none holds the previous chip
    // while the edge is in material (docs/paper-notes.md items 1 and 3).
    if (cut > 0) return chip_sum / cut;
    return material ? held_chip : 0.0;
  }
  // Chip at the edge's current position: the truncated length of a dexel there, projected on
  // the direction from the tool centre to the edge (Eq. 6 evaluated at e_{j,n}).
  return material ? (e1.x - boundary) * std::abs(dir1.x) : 0.0;
}

inline std::uint32_t ParallelDexels::arc_piece(const StepContext& ctx, double sa, double sb, double ya, double yb,
                                               Vec2 dir_a, Vec2 dir_b, bool front, Observer me,
                                               DexelRange r) noexcept {
  const double tol = tolerance_;
  const double radius = radius_;
  const Vec2 tcp0 = ctx.tcp0, dT = ctx.dT;
  // Upper bound of the edge's x on this piece: cos(phi) is monotone on a piece unless a front
  // piece passes phi = 0, so x is at most T_x,max + R max(cos at the ends), or T_x,max + R. Dexels
  // starting beyond it cannot be reached and are passed over before any square root. An empty
  // dexel starts at x_end: one comparison with the smaller limit passes over both.
  const bool passes_zero = front & (dir_a.y < 0.0) & (dir_b.y > 0.0);
  const double x_reach = tcp0.x + std::max(sa * dT.x, sb * dT.x) +
                         radius * (passes_zero ? 1.0 : std::max(dir_a.x, dir_b.x)) + tol;
  const double x_limit = std::min(x_reach, field_.x_end());
  const double sign = 2.0 * static_cast<double>(front) - 1.0;  // front branch: cos(phi) >= 0
  const double inv_radius = 1.0 / radius;

  // The crossing of dexel i: sin(phi) = (y_i - T_y(s)) / R on this branch, and s from the angle
  // turned since dir_a. When the centre moves in y, T_y depends on s: start from the linear
  // estimate and iterate once more.
  const auto crossings = [&](auto moving_y) __attribute__((always_inline)) {
    constexpr bool kMovingY = decltype(moving_y)::value;
    const double dy_piece = yb - ya;
    const double s_per_y = (kMovingY && dy_piece != 0.0) ? (sb - sa) / dy_piece : 0.0;
    std::uint32_t count = 0;
    for (std::size_t i = r.begin; i < r.end; ++i) {
      const double xs = field_.x_start(i);
      if (xs >= x_limit) continue;
      const double yi = field_.y(i);
      double s = kMovingY ? clamp_to(sa + (yi - ya) * s_per_y, sa, sb) : sa;
      double c = 0.0;
      bool reachable = true;
      for (int it = 0; it < (kMovingY ? 2 : 1); ++it) {
        const double q = (yi - (tcp0.y + s * dT.y)) * inv_radius;
        if (std::abs(q) > 1.0 + 1e-12) {
          reachable = false;
          break;
        }
        const double qc = clamp_to(q, -1.0, 1.0);
        c = sign * std::sqrt(1.0 - qc * qc);
        const double sin_d = clamp_to(dir_a.x * qc - dir_a.y * c, -1.0, 1.0);  // from dir_a
        s = clamp_to(sa + step_asin(sin_d, ctx.short_asin) * ctx.inv_dphi, sa, sb);
      }
      if (!reachable) continue;
      const double cx = tcp0.x + s * dT.x + radius * c;
      if (cx <= xs + tol) continue;
      if constexpr (kMovingY) {
        // The last iteration moved s: the recorded arc's offset is recomputed for the centre at s.
        field_.cut(i, cx, tcp0.y + s * dT.y, ctx.drift, me);
      } else {
        // With the centre fixed in y, R |c| is exactly the recorded arc's offset R cos(psi_i).
        field_.cut(i, cx, tcp0.y, ctx.drift, radius * std::abs(c), me);
      }
      ++count;
    }
    return count;
  };
  return dT.y != 0.0 ? crossings(std::true_type{}) : crossings(std::false_type{});
}

}  // namespace dexelmill
