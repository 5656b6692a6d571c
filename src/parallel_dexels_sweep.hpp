// The single field's per-step kernels (ParallelDexels::cut and its arc pieces), defined here so
// that the simulator's tooth loop (src/simulator.cpp) inlines them; src/parallel_dexels.cpp has
// the rest.
#pragma once

#include <algorithm>
#include <cmath>
#include <type_traits>

#include "dexelmill/parallel_dexels.hpp"
#include "dexelmill/status.hpp"
#include "edge_sweep.hpp"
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
    // One piece on which the edge moves monotonically in y, or two split at the apex
    // (edge_sweep.hpp), each crossing each dexel once.
    edge::Piece p[2];
    if (edge::split(ctx, dir0, dir1, e0.y, e1.y, radius_, 0, p) == 1) {
      const DexelRange r = field_.sweep(p[0].va, p[0].vb, tol, &hint);
      before = field_.boundary_from(hint, e1.y, me);
      cut = arc_piece(ctx, p[0], me, r);
    } else {
      const DexelRange r0 = field_.sweep(p[0].va, p[0].vb, tol, &hint);
      const DexelRange r1 = field_.sweep(p[1].va, p[1].vb, tol, &hint);
      before = field_.boundary_from(hint, e1.y, me);
      cut = arc_piece(ctx, p[0], me, r0) + arc_piece(ctx, p[1], me, r1);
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

inline std::uint32_t ParallelDexels::arc_piece(const StepContext& step, const edge::Piece& piece, Observer me,
                                               DexelRange r) noexcept {
  // Local copies: the cuts below write dexels through pointers, which the compiler cannot tell
  // from these (it would reload them on every dexel).
  const StepContext ctx = step;
  const edge::Piece p = piece;
  const double tol = tolerance_;
  const double radius = radius_;
  const Vec2 tcp0 = ctx.tcp0, dT = ctx.dT;
  const bool front = p.side > 0.0;  // front branch: cos(phi) >= 0
  // Upper bound of the edge's x on this piece: cos(phi) is monotone on a piece unless a front
  // piece passes phi = 0, so x is at most T_x,max + R max(cos at the ends), or T_x,max + R. Dexels
  // starting beyond it cannot be reached and are passed over before any square root. An empty
  // dexel starts at x_end: one comparison with the smaller limit passes over both.
  const bool passes_zero = front & (p.da.y < 0.0) & (p.db.y > 0.0);
  const double x_reach = tcp0.x + std::max(p.sa * dT.x, p.sb * dT.x) +
                         radius * (passes_zero ? 1.0 : std::max(p.da.x, p.db.x)) + tol;
  const double x_limit = std::min(x_reach, field_.x_end());
  const double inv_radius = 1.0 / radius;

  // The crossing of dexel i (edge::crossing); when the centre moves in y, from the linear
  // estimate in y on the piece.
  const auto crossings = [&](auto moving_y) __attribute__((always_inline)) {
    constexpr bool kMovingY = decltype(moving_y)::value;
    const double dy_piece = p.vb - p.va;
    const double s_per_y = (kMovingY && dy_piece != 0.0) ? (p.sb - p.sa) / dy_piece : 0.0;
    std::uint32_t count = 0;
    for (std::size_t i = r.begin; i < r.end; ++i) {
      const double xs = field_.x_start(i);
      if (xs >= x_limit) continue;
      const double yi = field_.y(i);
      const double s0 = kMovingY ? clamp_to(p.sa + (yi - p.va) * s_per_y, p.sa, p.sb) : p.sa;
      edge::Crossing c;
      if (!edge::crossing(ctx, p, yi, s0, inv_radius, 0, kMovingY, &c)) continue;
      const double cx = c.centre.x + radius * c.cu;
      if (cx <= xs + tol) continue;
      if constexpr (kMovingY) {
        // The recorded arc's offset is recomputed for the centre at the crossing.
        field_.cut(i, cx, c.centre.y, ctx.drift, me);
      } else {
        // With the centre fixed in y, R |cu| is exactly the recorded arc's offset R cos(psi_i).
        field_.cut(i, cx, tcp0.y, ctx.drift, radius * std::abs(c.cu), me);
      }
      ++count;
    }
    return count;
  };
  return dT.y != 0.0 ? crossings(std::true_type{}) : crossings(std::false_type{});
}

}  // namespace dexelmill
