#include "dexelmill/geometry.hpp"

#include <algorithm>

namespace dexelmill {

LineIntersection intersect_lines(Vec2 rb, Vec2 re, Vec2 e0, Vec2 e1, double tolerance) noexcept {
  const Vec2 d = re - rb;   // dexel direction
  const Vec2 p = e1 - e0;   // path direction
  const double ld = norm(d);
  const double lp = norm(p);
  LineIntersection out;

  // Degenerate dexel (a point): it meets the path if it lies on it.
  if (ld <= tolerance) {
    if (lp <= tolerance) {
      if (norm(e0 - rb) <= tolerance) out = {LineIntersection::Kind::collinear, 0.0, 1.0};
      return out;
    }
    const double dist = std::abs(cross(p, rb - e0)) / lp;
    if (dist <= tolerance) {
      out = {LineIntersection::Kind::collinear, 0.0, dot(rb - e0, p) / (lp * lp)};
    }
    return out;
  }

  // Matrix [d, -p]: det = cross(d, -p) = cross(p, d).
  const double det = cross(p, d);
  // Crossing unless the lines are parallel to within 1e-12 rad (or the path is a point).
  if (lp > tolerance && std::abs(det) > 1e-12 * ld * lp) {
    // Eq. (4): d lambda - p mu = e0 - rb.
    const Vec2 rhs = e0 - rb;
    out.kind = LineIntersection::Kind::crossing;
    out.lambda = cross(p, rhs) / det;
    out.mu = cross(d, rhs) / det;
    return out;
  }

  // Parallel, or the path is a point: on the dexel line or not.
  const double dist0 = std::abs(cross(d, e0 - rb)) / ld;
  const double dist1 = std::abs(cross(d, e1 - rb)) / ld;
  if (std::max(dist0, dist1) > tolerance) return out;  // parallel and apart
  const double l0 = dot(e0 - rb, d) / (ld * ld);
  const double l1 = dot(e1 - rb, d) / (ld * ld);
  out.kind = LineIntersection::Kind::collinear;
  if (l1 >= l0) {
    out.lambda = l1;
    out.mu = 1.0;
  } else {
    out.lambda = l0;
    out.mu = 0.0;
  }
  return out;
}

bool segments_intersect(const LineIntersection& hit, Vec2 rb, Vec2 re, Vec2 e0, Vec2 e1,
                        double tolerance) noexcept {
  if (hit.kind == LineIntersection::Kind::parallel) return false;
  const double ld = norm(re - rb);
  const double lp = norm(e1 - e0);
  const double tol_lambda = ld > 0.0 ? tolerance / ld : 0.0;
  const double tol_mu = lp > 0.0 ? tolerance / lp : 0.0;
  if (hit.kind == LineIntersection::Kind::collinear) {
    // Overlap of two collinear segments: the path reaches the dexel's extent.
    const double l0 = ld > 0.0 ? dot(e0 - rb, re - rb) / (ld * ld) : 0.0;
    const double l1 = ld > 0.0 ? dot(e1 - rb, re - rb) / (ld * ld) : 0.0;
    return std::max(l0, l1) >= -tol_lambda && std::min(l0, l1) <= 1.0 + tol_lambda;
  }
  return hit.lambda >= -tol_lambda && hit.lambda <= 1.0 + tol_lambda && hit.mu >= -tol_mu &&
         hit.mu <= 1.0 + tol_mu;
}

}  // namespace dexelmill
