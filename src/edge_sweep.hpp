// The shared edge kinematics of both workpieces' kernels (ParallelDexels, DexelGrid), written
// once: where a tooth's edge, turning with the spindle while the tool centre moves along the
// step's chord, crosses a line of material.
//
// Lines lie at a fixed across-coordinate v; `axis` 0: lines along x (across = y), the paper's
// dexels and the general grid's family 0; 1: lines along y (across = x), the grid's family 1.
// Over one step the edge is at T(s) + R dir(s), s in [0, 1] the fraction of the step, T moving
// from tcp0 by s dT, dir turning by s dphi.
//  - A step is split into pieces on which the edge's across-coordinate is monotone, so that each
//    line is crossed at most once per piece: at the apex where the direction's along component
//    changes sign (at most once in a step of less than a quarter turn: split), or at
//    every such angle for wider steps (for_each_wide_piece).
//  - On a piece the crossing of line v solves across(T(s)) + R across(dir) = v on the piece's
//    branch (the sign of along(dir) there): once for a centre fixed across the lines, twice from a
//    linear estimate when it moves (the crossing then taken for the centre at the final s).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "dexelmill/geometry.hpp"
#include "dexelmill/tool.hpp"
#include "dexelmill/workpiece.hpp"
#include "fast_math.hpp"

namespace dexelmill::edge {

inline double along(Vec2 p, int axis) noexcept { return axis == 0 ? p.x : p.y; }
inline double across(Vec2 p, int axis) noexcept { return axis == 0 ? p.y : p.x; }
// The unit vector with components (along, across) in the axis' frame.
inline Vec2 direction(double along_c, double across_c, int axis) noexcept {
  return axis == 0 ? Vec2{along_c, across_c} : Vec2{across_c, along_c};
}

// A piece of the edge's path over [sa, sb] on which its across-coordinate runs monotonically from
// va to vb; da, db the directions at its ends; side the sign of along(dir) on it (+1 or -1).
struct Piece {
  double sa = 0.0, sb = 1.0;
  double va = 0.0, vb = 0.0;
  Vec2 da{}, db{};
  double side = 1.0;
};

// Steps of less than a quarter turn: one piece, or two split at the apex, into out[0..n); returns
// n. va0, vb1: the edge's across-coordinates at the step's ends.
[[gnu::always_inline]] inline int split(const StepContext& ctx, Vec2 dir0, Vec2 dir1, double va0, double vb1,
                                        double radius, int axis, Piece* out) noexcept {
  const double a0 = along(dir0, axis), a1 = along(dir1, axis);
  if ((a0 >= 0.0) == (a1 >= 0.0)) {
    out[0] = Piece{0.0, 1.0, va0, vb1, dir0, dir1, a0 + a1 >= 0.0 ? 1.0 : -1.0};
    return 1;
  }
  // The edge passes the apex (along(dir) changes sign), where it turns across: the angle to it
  // has the sine |along(dir0)|.
  const double turn_side = across(dir0, axis) + across(dir1, axis) >= 0.0 ? 1.0 : -1.0;
  const double s_apex = std::min(step_asin(std::min(std::abs(a0), 1.0), ctx.short_asin) * ctx.inv_dphi, 1.0);
  const double v_apex = across(ctx.tcp0, axis) + s_apex * across(ctx.dT, axis) + turn_side * radius;
  const Vec2 apex = direction(0.0, turn_side, axis);
  out[0] = Piece{0.0, s_apex, va0, v_apex, dir0, apex, a0 >= 0.0 ? 1.0 : -1.0};
  out[1] = Piece{s_apex, 1.0, v_apex, vb1, apex, dir1, a1 >= 0.0 ? 1.0 : -1.0};
  return 2;
}

// Where the edge crosses a line: the fraction s of the step, the centre T(s) there and the
// direction's components (along cu, across q) at the crossing.
struct Crossing {
  double s = 0.0;
  Vec2 centre{};
  double q = 0.0, cu = 0.0;
};

// The crossing of the line at across-coordinate v on a piece (steps of less than a quarter turn):
// false where the edge does not reach it. s0: the estimate to start from (linear in v on the
// piece); moving: the centre moves across the lines in this step.
[[gnu::always_inline]] inline bool crossing(const StepContext& ctx, const Piece& p, double v, double s0,
                                            double inv_radius, int axis, bool moving, Crossing* out) noexcept {
  const double t0 = across(ctx.tcp0, axis), dt = across(ctx.dT, axis);
  double s = s0, q = 0.0, cu = 0.0;
  for (int it = 0; it < (moving ? 2 : 1); ++it) {
    const double qq = (v - (t0 + s * dt)) * inv_radius;
    if (std::abs(qq) > 1.0 + 1e-12) return false;
    q = clamp_to(qq, -1.0, 1.0);
    cu = p.side * std::sqrt(1.0 - q * q);
    // The angle turned since da: its sine is cross(da, dir).
    const double sin_turn = clamp_to(cross(p.da, direction(cu, q, axis)), -1.0, 1.0);
    s = clamp_to(p.sa + step_asin(sin_turn, ctx.short_asin) * ctx.inv_dphi, p.sa, p.sb);
  }
  out->s = s;
  out->centre = ctx.tcp0 + s * ctx.dT;
  if (moving) {  // the last iteration moved s: the crossing is taken for the centre there
    q = clamp_to((v - across(out->centre, axis)) * inv_radius, -1.0, 1.0);
    cu = p.side * std::sqrt(1.0 - q * q);
  }
  out->q = q;
  out->cu = cu;
  return true;
}

// Steps of a quarter turn or more: pieces between the angles where the edge's across-coordinate
// turns (phi = pi/2 + k pi for axis 0, k pi for axis 1), from phi0 (the tooth's angle at the
// step's start) over dphi. f(piece, pa, pb, mid) with the piece's angles; the sum is returned.
template <class F>
inline std::uint32_t for_each_wide_piece(const StepContext& ctx, double phi0, double radius, int axis, F&& f) {
  const double apex0 = axis == 0 ? 0.5 * kPi : 0.0;
  const double a1 = phi0 + ctx.dphi;
  double split = apex0 + kPi * (std::floor((phi0 - apex0) / kPi) + 1.0);
  std::uint32_t count = 0;
  for (double pa = phi0; pa < a1; split += kPi) {
    const double pb = std::min(split, a1);
    const double sa = (pa - phi0) * ctx.inv_dphi, sb = (pb - phi0) * ctx.inv_dphi;
    const Vec2 da{std::cos(pa), std::sin(pa)}, db{std::cos(pb), std::sin(pb)};
    const double mid = 0.5 * (pa + pb);
    const double side = along(Vec2{std::cos(mid), std::sin(mid)}, axis) >= 0.0 ? 1.0 : -1.0;
    const Piece piece{sa, sb, across(ctx.tcp0 + sa * ctx.dT, axis) + radius * across(da, axis),
                      across(ctx.tcp0 + sb * ctx.dT, axis) + radius * across(db, axis), da, db, side};
    count += f(piece, pa, pb, mid);
    pa = pb;
  }
  return count;
}

// The crossing of line v on a wide step's piece (angles pa..pb, middle mid): the angle on the
// piece's branch with the centre at the estimate, then s at that angle; twice.
inline bool wide_crossing(const StepContext& ctx, const Piece& p, double pa, double pb, double mid, double phi0,
                          double v, double radius, int axis, Crossing* out) noexcept {
  constexpr double kTwoPi = 2.0 * kPi;
  double s = p.vb != p.va ? clamp_to(p.sa + (v - p.va) / (p.vb - p.va) * (p.sb - p.sa), p.sa, p.sb) : p.sa;
  const bool moving = across(ctx.dT, axis) != 0.0;
  for (int it = 0; it < (moving ? 2 : 1); ++it) {
    const double q = (v - across(ctx.tcp0 + s * ctx.dT, axis)) / radius;
    if (std::abs(q) > 1.0 + 1e-12) return false;
    const double qc = clamp_to(q, -1.0, 1.0);
    const double cu = p.side * std::sqrt(1.0 - qc * qc);
    const Vec2 d = direction(cu, qc, axis);
    double phi = std::atan2(d.y, d.x);
    phi += kTwoPi * std::round((mid - phi) / kTwoPi);
    phi = clamp_to(phi, pa, pb);
    s = ctx.dphi > 0.0 ? (phi - phi0) * ctx.inv_dphi : p.sa;
  }
  out->s = s;
  out->centre = ctx.tcp0 + s * ctx.dT;
  out->q = clamp_to((v - across(out->centre, axis)) / radius, -1.0, 1.0);
  out->cu = p.side * std::sqrt(1.0 - out->q * out->q);
  return true;
}

}  // namespace dexelmill::edge
