#include "dexelmill/outline.hpp"

#include <algorithm>
#include <cmath>
#include "text.hpp"

#include "dexelmill/error.hpp"

namespace dexelmill {

Outline Outline::rectangle(double x0, double x1, double y0, double y1) {
  Outline o;
  o.outer = {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
  return o;
}

Outline Outline::mirrored_y() const {
  Outline m = *this;
  for (Vec2& p : m.outer) p.y = -p.y;
  for (auto& h : m.holes) {
    for (Vec2& p : h) p.y = -p.y;
  }
  return m;
}

double polygon_area(const std::vector<Vec2>& p) noexcept {
  double a = 0.0;
  const std::size_t n = p.size();
  for (std::size_t i = 0; i < n; ++i) a += cross(p[i], p[(i + 1) % n]);
  return 0.5 * a;
}

double outline_area(const Outline& o) noexcept {
  double a = std::abs(polygon_area(o.outer));
  for (const auto& h : o.holes) a -= std::abs(polygon_area(h));
  return a;
}

namespace {

// Whether segments ab and cd share a point (touching counts).
bool segments_meet(Vec2 a, Vec2 b, Vec2 c, Vec2 d) {
  const auto orient = [](Vec2 p, Vec2 q, Vec2 r) {
    const double v = cross(q - p, r - p);
    return v > 0.0 ? 1 : v < 0.0 ? -1 : 0;
  };
  const auto on_segment = [](Vec2 p, Vec2 q, Vec2 r) {  // r collinear with pq: between them?
    return std::min(p.x, q.x) <= r.x && r.x <= std::max(p.x, q.x) && std::min(p.y, q.y) <= r.y &&
           r.y <= std::max(p.y, q.y);
  };
  const int o1 = orient(a, b, c), o2 = orient(a, b, d), o3 = orient(c, d, a), o4 = orient(c, d, b);
  if (o1 != o2 && o3 != o4) return true;
  if (o1 == 0 && on_segment(a, b, c)) return true;
  if (o2 == 0 && on_segment(a, b, d)) return true;
  if (o3 == 0 && on_segment(c, d, a)) return true;
  if (o4 == 0 && on_segment(c, d, b)) return true;
  return false;
}

// Even-odd point-in-polygon test.
bool inside(const std::vector<Vec2>& p, Vec2 q) {
  bool in = false;
  const std::size_t n = p.size();
  for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
    if ((p[i].y > q.y) != (p[j].y > q.y) &&
        q.x < p[j].x + (q.y - p[j].y) * (p[i].x - p[j].x) / (p[i].y - p[j].y)) {
      in = !in;
    }
  }
  return in;
}

void check_polygon(const std::vector<Vec2>& p, const std::string& key) {
  const std::size_t n = p.size();
  if (n < 3) {
    throw ConfigError(text::format("{} has {} vertices: a polygon needs at least 3", key, n));
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(p[i].x) || !std::isfinite(p[i].y) || std::abs(p[i].x) > 100.0 ||
        std::abs(p[i].y) > 100.0) {
      throw ConfigError(text::format("{}[{}] = [{}, {}] is out of range: allowed finite, |x|, |y| "
                                    "<= 100 m", key, i, p[i].x, p[i].y));
    }
    const Vec2 q = p[(i + 1) % n];
    if (q.x == p[i].x && q.y == p[i].y) {
      throw ConfigError(text::format("{}[{}] repeats the vertex before it: the edge has no length", key,
                                    (i + 1) % n));
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      const bool adjacent = j == i + 1 || (i == 0 && j == n - 1);
      if (adjacent) {
        // Neighbours share a vertex; they must not fold back onto each other.
        const Vec2 a = p[i], b = p[(i + 1) % n], c = p[j], d = p[(j + 1) % n];
        const Vec2 shared = (j == i + 1) ? b : a;
        const Vec2 u = (j == i + 1) ? a - b : b - a;
        const Vec2 w = (j == i + 1) ? d - c : c - d;
        if (cross(u, w) == 0.0 && dot(u, w) > 0.0) {
          throw ConfigError(text::format("{}: the edges at vertex [{}, {}] fold back onto each other",
                                        key, shared.x, shared.y));
        }
        continue;
      }
      if (segments_meet(p[i], p[(i + 1) % n], p[j], p[(j + 1) % n])) {
        throw ConfigError(text::format(
            "{} is self-intersecting: edge {} ([{}, {}] to [{}, {}]) meets edge {} ([{}, {}] to "
            "[{}, {}])",
            key, i, p[i].x, p[i].y, p[(i + 1) % n].x, p[(i + 1) % n].y, j, p[j].x, p[j].y,
            p[(j + 1) % n].x, p[(j + 1) % n].y));
      }
    }
  }
  if (!(std::abs(polygon_area(p)) > 0.0)) {
    throw ConfigError(text::format("{} encloses no area (degenerate polygon)", key));
  }
}

bool polygons_meet(const std::vector<Vec2>& a, const std::vector<Vec2>& b) {
  for (std::size_t i = 0; i < a.size(); ++i) {
    for (std::size_t j = 0; j < b.size(); ++j) {
      if (segments_meet(a[i], a[(i + 1) % a.size()], b[j], b[(j + 1) % b.size()])) return true;
    }
  }
  return false;
}

}  // namespace

void check_outline(const Outline& o, const std::string& key) {
  check_polygon(o.outer, key);
  for (std::size_t h = 0; h < o.holes.size(); ++h) {
    const std::string hk = text::format("workpiece.holes[{}]", h);
    check_polygon(o.holes[h], hk);
    if (polygons_meet(o.outer, o.holes[h]) || !inside(o.outer, o.holes[h][0])) {
      throw ConfigError(text::format("{} is not strictly inside {}", hk, key));
    }
    for (std::size_t g = 0; g < h; ++g) {
      if (polygons_meet(o.holes[g], o.holes[h]) || inside(o.holes[g], o.holes[h][0]) ||
          inside(o.holes[h], o.holes[g][0])) {
        throw ConfigError(text::format("{} meets or contains workpiece.holes[{}]: holes must lie apart",
                                      hk, g));
      }
    }
  }
}

void line_crossings(const Outline& o, int axis, double v, std::vector<LineCrossing>* out) {
  out->clear();
  const auto add = [&](const std::vector<Vec2>& p) {
    const std::size_t n = p.size();
    for (std::size_t i = 0; i < n; ++i) {
      const Vec2 a = p[i], b = p[(i + 1) % n];
      // In the family's coordinates: u along the line, w across it.
      const double ua = axis == 0 ? a.x : a.y, wa = axis == 0 ? a.y : a.x;
      const double ub = axis == 0 ? b.x : b.y, wb = axis == 0 ? b.y : b.x;
      if ((wa <= v) == (wb <= v)) continue;  // half-open: each vertex on one side only
      const double slope = (ub - ua) / (wb - wa);
      out->push_back({ua + (v - wa) * slope, slope});
    }
  };
  add(o.outer);
  for (const auto& h : o.holes) add(h);
  std::sort(out->begin(), out->end(), [](const LineCrossing& l, const LineCrossing& r) { return l.u < r.u; });
}

std::vector<double> crossings_along(const Outline& o, Vec2 p, Vec2 dir) {
  std::vector<double> s;
  const Vec2 n{-dir.y, dir.x};
  const auto add = [&](const std::vector<Vec2>& poly) {
    for (std::size_t i = 0; i < poly.size(); ++i) {
      const Vec2 a = poly[i] - p, b = poly[(i + 1) % poly.size()] - p;
      const double da = dot(a, n), db = dot(b, n);
      if ((da <= 0.0) == (db <= 0.0)) continue;
      const double w = da / (da - db);
      s.push_back(dot(a + w * (b - a), dir));
    }
  };
  add(o.outer);
  for (const auto& h : o.holes) add(h);
  std::sort(s.begin(), s.end());
  return s;
}

}  // namespace dexelmill
