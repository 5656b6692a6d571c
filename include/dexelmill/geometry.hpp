// Plane geometry of the cutting model: points, and the intersection of a dexel with an edge path
// (paper Eq. 1-5).
#pragma once

// dexelmill is C++20 (std::numbers, std::span, designated initializers): say so at once to a build
// that uses an older standard (an FMU importer's default).
#if __cplusplus < 202002L
#error "dexelmill needs C++20: compile with -std=c++20 (g++ 12 or later, clang 14 or later)"
#endif

#include <cmath>

namespace dexelmill {

struct Vec2 {
  double x = 0.0;
  double y = 0.0;
};

constexpr Vec2 operator+(Vec2 a, Vec2 b) noexcept { return {a.x + b.x, a.y + b.y}; }
constexpr Vec2 operator-(Vec2 a, Vec2 b) noexcept { return {a.x - b.x, a.y - b.y}; }
constexpr Vec2 operator*(double s, Vec2 a) noexcept { return {s * a.x, s * a.y}; }
constexpr double dot(Vec2 a, Vec2 b) noexcept { return a.x * b.x + a.y * b.y; }
// z-component of the cross product a x b.
constexpr double cross(Vec2 a, Vec2 b) noexcept { return a.x * b.y - a.y * b.x; }
inline double norm(Vec2 a) noexcept { return std::hypot(a.x, a.y); }
// a turned counter-clockwise by angle (rad) about the origin.
inline Vec2 rotated(Vec2 a, double angle) noexcept {
  const double c = std::cos(angle), s = std::sin(angle);
  return {c * a.x - s * a.y, s * a.x + c * a.y};
}

// Solution of Eq. (4): the dexel line r_b + lambda (r_e - r_b) against the edge path line
// e_0 + mu (e_1 - e_0).
struct LineIntersection {
  enum class Kind {
    crossing,   // the lines cross once at (lambda, mu)
    parallel,   // parallel and apart, or a degenerate input off the other line: no solution
    collinear,  // on one line; (lambda, mu) is the path point that reaches farthest along the dexel
  };
  Kind kind = Kind::parallel;
  double lambda = 0.0;
  double mu = 0.0;
};

// Solves Eq. (4) by Cramer's rule. Robust to the degenerate cases of a stopped spindle with zero
// feed (the path is a point), a path along the dexel, and a dexel of zero length: `tolerance` is
// the length below which a distance counts as zero. Never divides by zero, never returns NaN for
// finite input.
LineIntersection intersect_lines(Vec2 rb, Vec2 re, Vec2 e0, Vec2 e1, double tolerance) noexcept;

// Eq. (5): both parameters in [0, 1], widened by `tolerance` (a length) on the dexel and the path.
bool segments_intersect(const LineIntersection& hit, Vec2 rb, Vec2 re, Vec2 e0, Vec2 e1,
                        double tolerance) noexcept;

}  // namespace dexelmill
