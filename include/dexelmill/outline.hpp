// A planar workpiece outline: a simple polygon with optional holes (m), and the material intervals
// a straight line through it meets. Set-up time only (allocates, throws).
#pragma once

#include <string>
#include <vector>

#include "dexelmill/geometry.hpp"

namespace dexelmill {

struct Outline {
  std::vector<Vec2> outer;               // a simple polygon, either orientation; empty: none given
  std::vector<std::vector<Vec2>> holes;  // simple polygons inside `outer`, apart from each other
  bool empty() const noexcept { return outer.empty(); }
  // The rectangle [x0, x1] x [y0, y1] as an outline.
  static Outline rectangle(double x0, double x1, double y0, double y1);
  Outline mirrored_y() const;  // (x, y) -> (x, -y)
};

// Signed area of a polygon (m^2, positive counter-clockwise) and the material area of an outline.
double polygon_area(const std::vector<Vec2>& p) noexcept;
double outline_area(const Outline& o) noexcept;

// Throws ConfigError, naming `key` ("workpiece.outline") and the offending vertex or edges, for an
// outline with fewer than 3 vertices, a non-finite or repeated vertex, zero area, crossing or
// touching edges, or a hole that is not strictly inside the outline and apart from the others.
void check_outline(const Outline& o, const std::string& key);

// Where the boundary crosses the line {p : p.v = v} of one family: axis 0 is the line along x at
// y = v, axis 1 the line along y at x = v. Each crossing gives the coordinate along the line and
// the boundary's slope d(along)/d(v) there. A vertex on the line counts once per side
// (half-open rule), so the crossings pair up, in order, into material intervals.
struct LineCrossing {
  double u = 0.0;
  double slope = 0.0;
};
void line_crossings(const Outline& o, int axis, double v, std::vector<LineCrossing>* out);

// Where the line p + s dir (dir a unit vector) crosses the boundary: the values of s, sorted; they
// pair up into the material intervals along the line (half-open rule, as above).
std::vector<double> crossings_along(const Outline& o, Vec2 p, Vec2 dir);

}  // namespace dexelmill
