#include "dexelmill/height_field.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "dexelmill/error.hpp"
#include "text.hpp"

namespace dexelmill {

namespace {
// floor() and ceil() of a value within the int range, without a call to the library (the core is
// built for the baseline x86-64, which has no rounding instruction).
inline int floor_int(double x) noexcept {
  const int i = static_cast<int>(x);
  return i - (x < static_cast<double>(i));
}
inline int ceil_int(double x) noexcept {
  const int i = static_cast<int>(x);
  return i + (x > static_cast<double>(i));
}
// Clamped into [lo, hi] before the conversion (far outside the grid, or not a number).
inline double within(double x, double lo, double hi) noexcept { return x > lo ? (x < hi ? x : hi) : lo; }
// The outline's bounding box.
void box_of(const Outline& o, double* xa, double* xb, double* ya, double* yb) noexcept {
  *xa = *xb = o.outer[0].x;
  *ya = *yb = o.outer[0].y;
  for (const Vec2& p : o.outer) {
    *xa = std::min(*xa, p.x);
    *xb = std::max(*xb, p.x);
    *ya = std::min(*ya, p.y);
    *yb = std::max(*yb, p.y);
  }
}
}  // namespace

void HeightField::setup(const Outline& outline, double z_bottom, double z_top, double cell) {
  double xa = 0.0, xb = 0.0, ya = 0.0, yb = 0.0;
  box_of(outline, &xa, &xb, &ya, &yb);
  d_ = cell;
  inv_d_ = 1.0 / cell;
  x0_ = xa;
  y0_ = ya;
  nx_ = std::max(1, static_cast<int>(std::ceil((xb - xa) * inv_d_ - 1e-9)));
  ny_ = std::max(1, static_cast<int>(std::ceil((yb - ya) * inv_d_ - 1e-9)));
  const std::size_t n = static_cast<std::size_t>(nx_) * static_cast<std::size_t>(ny_);
  if (n > kMaxCells) {
    throw ConfigError(text::format("the solid block's height field needs {} x {} cells of {} m (at most {}): raise "
                                  "workpiece.spacing",
                                  nx_, ny_, cell, kMaxCells));
  }
  z_bottom_ = z_bottom;
  z_top_ = z_top;
  volume0_ = outline_area(outline) * (z_top - z_bottom);
  std::size_t vertices = outline.outer.size();
  for (const auto& h : outline.holes) vertices += h.size();
  cross_.reserve(vertices + 8);
  cells_.resize(n);
  cells0_.resize(n);
  fill(outline);
}

bool HeightField::rebuild(const Outline& outline) noexcept {
  // The same extent (the mirrored frame's outline: its box moves, its size stays).
  double xa = 0.0, xb = 0.0, ya = 0.0, yb = 0.0;
  box_of(outline, &xa, &xb, &ya, &yb);
  const int nx = std::max(1, static_cast<int>(std::ceil((xb - xa) * inv_d_ - 1e-9)));
  const int ny = std::max(1, static_cast<int>(std::ceil((yb - ya) * inv_d_ - 1e-9)));
  if (nx != nx_ || ny != ny_) return false;
  std::size_t vertices = outline.outer.size();
  for (const auto& h : outline.holes) vertices += h.size();
  if (vertices + 8 > cross_.capacity()) return false;
  x0_ = xa;
  y0_ = ya;
  return fill(outline);
}

bool HeightField::fill(const Outline& outline) noexcept {
  for (int j = 0; j < ny_; ++j) {
    const double y = y0_ + (j + 0.5) * d_;
    Cell* row = &cells0_[static_cast<std::size_t>(j) * nx_];
    for (int i = 0; i < nx_; ++i) row[i] = Cell{z_bottom_, z_bottom_};
    cross_.clear();
    line_crossings(outline, 0, y, &cross_);
    for (std::size_t k = 0; k + 1 < cross_.size(); k += 2) {
      int i0 = 0, i1 = 0;
      columns(cross_[k].u, cross_[k + 1].u, &i0, &i1);
      for (int i = i0; i < i1; ++i) row[i] = Cell{z_top_, z_top_};
    }
  }
  reset();
  return true;
}

void HeightField::columns(double xa, double xb, int* i0, int* i1) const noexcept {
  // Centre of column i: x0 + (i + 1/2) d, inside [xa, xb].
  const double n = static_cast<double>(nx_);
  *i0 = ceil_int(within((xa - x0_) * inv_d_ - 0.5, -1.0, n));
  *i1 = floor_int(within((xb - x0_) * inv_d_ - 0.5, -1.0, n)) + 1;
  if (*i0 < 0) *i0 = 0;
  if (*i1 > nx_) *i1 = nx_;
}

void HeightField::lower(Cell& c, double z, Observer by) noexcept {
  // A second lowering within the same pass of the same tooth keeps the top from before the pass.
  const bool same_pass = by.tooth >= 0 && c.tooth == by.tooth && by.angle - c.angle < std::numbers::pi;
  if (!same_pass) c.before = c.top;
  c.top = z;
  c.tooth = by.tooth;
  c.angle = by.tooth >= 0 ? by.angle : -std::numeric_limits<double>::infinity();
}

bool HeightField::sweep_side(Vec2 c0, Vec2 c1, double r, double z, double* highest) noexcept {
  z = std::max(z, z_bottom_);
  const double r2 = r * r;
  const double m = static_cast<double>(ny_);
  const int j0 = std::max(0, ceil_int(within((c1.y - r - y0_) * inv_d_ - 0.5, -1.0, m)));
  const int j1 = std::min(ny_ - 1, floor_int(within((c1.y + r - y0_) * inv_d_ - 0.5, -1.0, m)));
  bool removed = false;
  const Observer side{-1, 0.0};
  for (int j = j0; j <= j1; ++j) {
    const double y = y0_ + (j + 0.5) * d_;
    const double q1 = r2 - (y - c1.y) * (y - c1.y);
    if (q1 < 0.0) continue;
    const double w1 = std::sqrt(q1);
    const double a1 = c1.x - w1, b1 = c1.x + w1;
    // The new disc's chord less the old one's: at most two pieces.
    double pieces[2][2] = {{a1, b1}, {1.0, 0.0}};
    const double q0 = r2 - (y - c0.y) * (y - c0.y);
    if (q0 > 0.0) {
      const double w0 = std::sqrt(q0);
      const double a0 = c0.x - w0, b0 = c0.x + w0;
      pieces[0][1] = std::min(b1, a0);
      pieces[1][0] = std::max(a1, b0);
      pieces[1][1] = b1;
    }
    Cell* row = &cells_[static_cast<std::size_t>(j) * nx_];
    for (const auto& p : pieces) {
      if (!(p[0] <= p[1])) continue;
      int i0 = 0, i1 = 0;
      columns(p[0], p[1], &i0, &i1);
      for (int i = i0; i < i1; ++i) {
        // The old disc's chord is open: a centre on its end was not covered.
        if (row[i].top > z) {
          lower(row[i], z, side);
          removed = true;
        }
        if (highest != nullptr && row[i].top > *highest) *highest = row[i].top;
      }
    }
  }
  return removed;
}

double HeightField::top_at(Vec2 p) const noexcept {
  const double fi = std::floor((p.x - x0_) * inv_d_), fj = std::floor((p.y - y0_) * inv_d_);
  if (!(fi >= 0.0 && fi < nx_ && fj >= 0.0 && fj < ny_)) return z_bottom_;
  return cells_[static_cast<std::size_t>(fj) * nx_ + static_cast<std::size_t>(fi)].top;
}

void HeightField::end_chips(Vec2 c, Vec2 dir, double r, double z, Observer me, std::span<double> chips) const noexcept {
  z = std::max(z, z_bottom_);
  const std::size_t samples = chips.size();
  const double step = r / static_cast<double>(samples);
  const double r2 = r * r;
  for (std::size_t k = 0; k < samples; ++k) {
    int i = 0, j = 0;
    const Cell* cl = cell_under(c, c + ((static_cast<double>(k) + 0.5) * step) * dir, dir, r2, &i, &j);
    const double top = cl == nullptr ? z_bottom_ : seen_top(*cl, me);
    chips[k] = std::max(0.0, top - z);
  }
}

const HeightField::Cell* HeightField::cell_under(Vec2 c, Vec2 p, Vec2 dir, double r2, int* ci, int* cj) const noexcept {
  const double n = static_cast<double>(nx_), m = static_cast<double>(ny_);
  int i = floor_int(within((p.x - x0_) * inv_d_, -1.0, n)), j = floor_int(within((p.y - y0_) * inv_d_, -1.0, m));
  // A cell whose centre lies outside the disc is the wall's (the end edges never sweep it; the
  // side edges cut it when the disc takes it in): near the rim the floor is the next cell in.
  for (int in = 0; in < 3; ++in) {
    const Vec2 off{x0_ + (i + 0.5) * d_ - c.x, y0_ + (j + 0.5) * d_ - c.y};
    if (dot(off, off) <= r2) break;
    p = p - d_ * dir;
    i = floor_int(within((p.x - x0_) * inv_d_, -1.0, n));
    j = floor_int(within((p.y - y0_) * inv_d_, -1.0, m));
  }
  if (!(i >= 0 && i < nx_ && j >= 0 && j < ny_)) return nullptr;
  *ci = i;
  *cj = j;
  return &cells_[static_cast<std::size_t>(j) * nx_ + static_cast<std::size_t>(i)];
}

void HeightField::profile_chips(Vec2 c, Vec2 dir, double z, Observer me, std::span<const double> rho,
                                std::span<double> chips) const noexcept {
  z = std::max(z, z_bottom_);
  const double rim = z + corner_;  // the periphery's height: above it the side edges cut
  const double r = flat_ + corner_, r2 = r * r;
  for (std::size_t k = 0; k < chips.size(); ++k) {
    int i = 0, j = 0;
    const Cell* cl = cell_under(c, c + rho[k] * dir, dir, r2, &i, &j);  // near the rim: the next cell in
    if (cl == nullptr) {
      chips[k] = 0.0;
      continue;
    }
    const double top = std::min(seen_top(*cl, me), rim);
    // At the cell's centre, where its top was recorded: the chip of the surfaces there (the
    // top is the surface a pass left at that point, the tool's surface now is measured there too).
    const double dx = x0_ + (i + 0.5) * d_ - c.x, dy = y0_ + (j + 0.5) * d_ - c.y;
    chips[k] = std::max(0.0, top - (z + surface(dx * dx + dy * dy)));
  }
}

double HeightField::intrusion(Vec2 c, double z) const noexcept {
  const double r = flat_ + corner_;
  const double m = static_cast<double>(ny_);
  const int j0 = std::max(0, ceil_int(within((c.y - r - y0_) * inv_d_ - 0.5, -1.0, m)));
  const int j1 = std::min(ny_ - 1, floor_int(within((c.y + r - y0_) * inv_d_ - 0.5, -1.0, m)));
  double most = -std::numeric_limits<double>::infinity();
  for (int j = j0; j <= j1; ++j) {
    const double dy = y0_ + (j + 0.5) * d_ - c.y;
    const double q = r * r - dy * dy;
    if (q < 0.0) continue;
    const double w = std::sqrt(q);
    int i0 = 0, i1 = 0;
    columns(c.x - w, c.x + w, &i0, &i1);
    const Cell* row = &cells_[static_cast<std::size_t>(j) * nx_];
    for (int i = i0; i < i1; ++i) {
      const double dx = x0_ + (i + 0.5) * d_ - c.x;
      most = std::max(most, row[i].top - (z + surface(dx * dx + dy * dy)));
    }
  }
  return most;
}

bool HeightField::sector_row(Vec2 c, Vec2 d0, Vec2 d1, double r2, double y, double* xa, double* xb) noexcept {
  const double dy = y - c.y;
  const double q = r2 - dy * dy;
  if (q < 0.0) return false;
  const double w = std::sqrt(q);
  double a = -w, b = w;  // dx = x - c.x
  // Left of d0: d0.y dx <= d0.x dy.
  if (d0.y > 0.0) {
    b = std::min(b, d0.x * dy / d0.y);
  } else if (d0.y < 0.0) {
    a = std::max(a, d0.x * dy / d0.y);
  } else if (d0.x * dy < 0.0) {
    return false;
  }
  // Right of d1: d1.y dx >= d1.x dy.
  if (d1.y > 0.0) {
    a = std::max(a, d1.x * dy / d1.y);
  } else if (d1.y < 0.0) {
    b = std::min(b, d1.x * dy / d1.y);
  } else if (d1.x * dy > 0.0) {
    return false;
  }
  if (!(a <= b)) return false;
  *xa = c.x + a;
  *xb = c.x + b;
  return true;
}

bool HeightField::sweep_sector(Vec2 c, Vec2 d0, Vec2 d1, double r, double z, Observer me, double* highest) noexcept {
  // The rows the sector spans: its apex, its two radii's ends and, where it contains them, the
  // disc's top and bottom.
  double ya = std::min(0.0, std::min(d0.y, d1.y)), yb = std::max(0.0, std::max(d0.y, d1.y));
  const auto contains = [&](Vec2 u) { return cross(d0, u) >= 0.0 && cross(u, d1) >= 0.0; };
  if (contains({0.0, 1.0})) yb = 1.0;
  if (contains({0.0, -1.0})) ya = -1.0;
  const double m = static_cast<double>(ny_);
  const int j0 = std::max(0, ceil_int(within((c.y + r * ya - y0_) * inv_d_ - 0.5, -1.0, m)));
  const int j1 = std::min(ny_ - 1, floor_int(within((c.y + r * yb - y0_) * inv_d_ - 0.5, -1.0, m)));
  const double r2 = r * r;
  bool removed = false;
  for (int j = j0; j <= j1; ++j) {
    double xa = 0.0, xb = 0.0;
    if (!sector_row(c, d0, d1, r2, y0_ + (j + 0.5) * d_, &xa, &xb)) continue;
    int i0 = 0, i1 = 0;
    columns(xa, xb, &i0, &i1);
    Cell* row = &cells_[static_cast<std::size_t>(j) * nx_];
    if (corner_ > 0.0) {
      const double dy = y0_ + (j + 0.5) * d_ - c.y;
      for (int i = i0; i < i1; ++i) {
        const double dx = x0_ + (i + 0.5) * d_ - c.x;
        const double zc = z + surface(dx * dx + dy * dy);
        if (row[i].top > zc) {
          lower(row[i], zc, me);
          removed = true;
        }
        if (highest != nullptr && row[i].top > *highest) *highest = row[i].top;
      }
      continue;
    }
    for (int i = i0; i < i1; ++i) {
      if (row[i].top > z) {
        lower(row[i], z, me);
        removed = true;
      }
    }
  }
  return removed;
}

bool HeightField::sweep_end(Vec2 c, Vec2 dir0, Vec2 dir1, double dphi, double r, double z, Observer me,
                            double* highest) noexcept {
  z = std::max(z, z_bottom_);
  if (!(dphi > 0.0)) return false;
  // Pieces of at most a quarter turn, each a convex sector.
  const int pieces = std::min(8, static_cast<int>(std::ceil(dphi / (0.5 * std::numbers::pi))));
  bool removed = false;
  if (pieces <= 1) return sweep_sector(c, dir0, dir1, r, z, me, highest);
  const double a = dphi / pieces, ca = std::cos(a), sa = std::sin(a);
  Vec2 d = dir0;
  for (int k = 0; k < pieces; ++k) {
    const Vec2 e = k + 1 == pieces ? dir1 : Vec2{d.x * ca - d.y * sa, d.x * sa + d.y * ca};
    removed = sweep_sector(c, d, e, r, z, me, highest) || removed;
    d = e;
  }
  return removed;
}

double HeightField::volume() const noexcept {
  double lost = 0.0;
  for (std::size_t k = 0; k < cells_.size(); ++k) lost += cells0_[k].top - cells_[k].top;
  return volume0_ - lost * d_ * d_;
}

}  // namespace dexelmill
