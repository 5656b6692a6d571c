#include "dexelmill/dexel_grid.hpp"

#include <algorithm>
#include "text.hpp"

#include "dexelmill/error.hpp"

namespace dexelmill {

void DexelGrid::setup(const Outline& outline, double spacing, int intervals, double tool_radius, int teeth,
                      double tolerance) {
  r2_ = tool_radius * tool_radius;
  radius_ = tool_radius;
  tolerance_ = tolerance;
  k_ = intervals;
  teeth_ = teeth;
  passage_.assign(kPassageBins, Passage{});
  spacing_ = spacing;
  min_piece_ = kMinPieceOfSpacing * spacing;
  std::size_t vertices = outline.outer.size();
  for (const auto& h : outline.holes) vertices += h.size();
  cross_.reserve(vertices + 2);  // a line meets each edge at most once
  const Box box = bounding_box(outline);
  for (int f = 0; f < 2; ++f) {
    const int lines = lines_over(f == 0 ? box.y1 - box.y0 : box.x1 - box.x0);
    count0_[f].assign(static_cast<std::size_t>(lines), 0);
    slot0_[f].assign(static_cast<std::size_t>(lines) * k_, Interval{});
    count_[f] = count0_[f];
    slot_[f] = slot0_[f];
    crossing_[f].assign(static_cast<std::size_t>(lines) * teeth_, Crossing{});
  }
  int f = 0, line = 0;
  std::size_t pieces = 0;
  if (!fill(outline, &f, &line, &pieces)) {
    throw ConfigError(text::format(
        "workpiece.outline: the line {} = {:g} m meets {} pieces of material, more than "
        "workpiece.intervals = {} per dexel; raise workpiece.intervals (at most 64)",
        f == 0 ? "y" : "x", family_[f].v(line), pieces, k_));
  }
}

DexelGrid::Box DexelGrid::bounding_box(const Outline& outline) noexcept {
  Box b{outline.outer[0].x, outline.outer[0].x, outline.outer[0].y, outline.outer[0].y};
  for (const Vec2& p : outline.outer) {
    b.x0 = std::min(b.x0, p.x);
    b.x1 = std::max(b.x1, p.x);
    b.y0 = std::min(b.y0, p.y);
    b.y1 = std::max(b.y1, p.y);
  }
  return b;
}

int DexelGrid::lines_over(double extent) const noexcept {
  return std::max(1, line_ceil(extent / spacing_ - 1e-9));
}

bool DexelGrid::fill(const Outline& outline, int* bad_family, int* bad_line, std::size_t* bad_pieces) noexcept {
  const Box box = bounding_box(outline);
  for (int f = 0; f < 2; ++f) {
    const double lo = f == 0 ? box.y0 : box.x0, hi = f == 0 ? box.y1 : box.x1;
    Family& fam = family_[f];
    fam.lines = lines_over(hi - lo);
    if (static_cast<std::size_t>(fam.lines) != count0_[f].size()) return false;  // another extent: not this set-up
    fam.dv = (hi - lo) / fam.lines;  // the bounding box exactly, at most `spacing`
    fam.inv_dv = 1.0 / fam.dv;
    fam.v0 = lo;
    std::fill(count0_[f].begin(), count0_[f].end(), 0);
    std::fill(slot0_[f].begin(), slot0_[f].end(), Interval{});
    for (int k = 0; k < fam.lines; ++k) {
      const double v = fam.v(k);
      line_crossings(outline, f, v, &cross_);  // within cross_'s capacity: no allocation
      const std::size_t pairs = cross_.size() / 2;
      if (pairs > static_cast<std::size_t>(k_)) {
        *bad_family = f;
        *bad_line = k;
        *bad_pieces = pairs;
        return false;
      }
      for (std::size_t p = 0; p < pairs; ++p) {
        Interval s;
        s.lo = GridBound::straight(cross_[2 * p].u, v, cross_[2 * p].slope);
        s.hi = GridBound::straight(cross_[2 * p + 1].u, v, cross_[2 * p + 1].slope);
        s.lo_prev = s.lo;
        s.hi_prev = s.hi;
        slot0_[f][k * k_ + p] = s;
      }
      count0_[f][k] = static_cast<std::uint8_t>(pairs);
    }
  }
  reset();
  return true;
}

bool DexelGrid::rebuild(const Outline& outline) noexcept {
  int f = 0, line = 0;
  std::size_t pieces = 0;
  return fill(outline, &f, &line, &pieces);
}

void DexelGrid::reset() noexcept {
  for (int f = 0; f < 2; ++f) {
    std::copy(count0_[f].begin(), count0_[f].end(), count_[f].begin());
    std::copy(slot0_[f].begin(), slot0_[f].end(), slot_[f].begin());
    std::fill(crossing_[f].begin(), crossing_[f].end(), Crossing{});
  }
  std::fill(passage_.begin(), passage_.end(), Passage{});
}

std::size_t DexelGrid::bytes() const noexcept {
  // The working copy and the initial one.
  std::size_t b = 0;
  for (int f = 0; f < 2; ++f) {
    b += 2 * (count_[f].size() + slot_[f].size() * sizeof(Interval)) + crossing_[f].size() * sizeof(Crossing);
  }
  b += passage_.size() * sizeof(Passage);
  return b;
}

void DexelGrid::set_lo(Interval& s, const GridBound& b, Observer by) noexcept {
  if (!own_pass(s.lo_owner, by)) s.lo_prev = s.lo;
  s.lo = b;
  s.lo_owner = {by.angle, by.tooth};
}

void DexelGrid::set_hi(Interval& s, const GridBound& b, Observer by) noexcept {
  if (!own_pass(s.hi_owner, by)) s.hi_prev = s.hi;
  s.hi = b;
  s.hi_owner = {by.angle, by.tooth};
}

bool DexelGrid::remove(int f, int line, double a, double b, const GridBound& at_a, const GridBound& at_b,
                       Observer by, bool* overflow) noexcept {
  std::uint8_t& n = count_[f][line];
  Interval* s = &slot_[f][static_cast<std::size_t>(line) * k_];
  bool removed = false;
  int i = 0;
  while (i < n) {
    Interval& iv = s[i];
    if (iv.hi.u <= a || iv.lo.u >= b) {  // apart
      ++i;
      continue;
    }
    removed = true;
    // A piece shorter than min_piece_ is dropped with the cut: the cusps a feed per tooth leaves
    // on a wall that runs along a line (it happens to lie within the scallop height of it) would
    // otherwise fill the line's pool with slivers of no consequence.
    const bool keep_lo = iv.lo.u < a - min_piece_, keep_hi = iv.hi.u > b + min_piece_;
    if (!keep_lo && !keep_hi) {  // all of it
      for (int m = i; m + 1 < n; ++m) s[m] = s[m + 1];
      --n;
      continue;
    }
    if (keep_lo && keep_hi) {  // split in two
      if (n >= k_) {
        *overflow = true;
        return removed;
      }
      for (int m = n; m > i + 1; --m) s[m] = s[m - 1];
      ++n;
      Interval upper = iv;
      // The new ends are fresh surfaces: before this cut the material ran through.
      upper.lo = at_b;
      upper.lo_prev = GridBound::unknown();
      upper.lo_owner = {by.angle, by.tooth};
      iv.hi = at_a;
      iv.hi_prev = GridBound::unknown();
      iv.hi_owner = {by.angle, by.tooth};
      s[i + 1] = upper;
      i += 2;
      continue;
    }
    if (keep_lo) {
      set_hi(iv, at_a, by);
    } else {
      set_lo(iv, at_b, by);
    }
    ++i;
  }
  return removed;
}

DexelGrid::Seen DexelGrid::material_at(int f, int line, double u, double v, Observer who, bool as_before,
                                       Span* out) const noexcept {
  const int n = count_[f][line];
  const Interval* s = &slot_[f][static_cast<std::size_t>(line) * k_];
  for (int i = 0; i < n; ++i) {
    const Interval& iv = s[i];
    const GridBound& lo = as_before && own_pass(iv.lo_owner, who) ? iv.lo_prev : iv.lo;
    const GridBound& hi = as_before && own_pass(iv.hi_owner, who) ? iv.hi_prev : iv.hi;
    if (lo.is_unknown() || hi.is_unknown()) {
      // Split by this pass: only where the interval's other end rules u out is anything known.
      if ((lo.is_unknown() || lo.at(v, r2_) < u) && (hi.is_unknown() || u < hi.at(v, r2_))) return Seen::unknown;
      continue;
    }
    const double l = lo.at(v, r2_), h = hi.at(v, r2_);
    if (l < u && u < h) {
      *out = {l, h, lo.derivative(v, r2_), hi.derivative(v, r2_), &lo, &hi};
      return Seen::material;
    }
  }
  return Seen::air;
}

double DexelGrid::area(int f) const noexcept {
  double a = 0.0;
  const Family& fam = family_[f];
  for (int k = 0; k < fam.lines; ++k) {
    const Interval* s = &slot_[f][static_cast<std::size_t>(k) * k_];
    for (int i = 0; i < count_[f][k]; ++i) a += s[i].hi.u - s[i].lo.u;
  }
  return a * fam.dv;
}

double DexelGrid::area() const noexcept { return 0.5 * (area(0) + area(1)); }

double DexelGrid::overlap(Vec2 c, double r) const noexcept {
  const Family& fam = family_[0];
  double best = 0.0;
  const int k0 = std::max(0, line_floor((c.y - r - fam.v0) * fam.inv_dv - 0.5));
  const int k1 = std::min(fam.lines - 1, line_ceil((c.y + r - fam.v0) * fam.inv_dv - 0.5));
  for (int k = k0; k <= k1; ++k) {
    const double dy = fam.v(k) - c.y;
    if (std::abs(dy) >= r) continue;
    const double w = std::sqrt(r * r - dy * dy);
    const Interval* s = &slot_[0][static_cast<std::size_t>(k) * k_];
    for (int i = 0; i < count_[0][k]; ++i) {
      best = std::max(best, std::min(c.x + w, s[i].hi.u) - std::max(c.x - w, s[i].lo.u));
    }
  }
  return best;
}

void DexelGrid::clear_disc(Vec2 c, double r, Observer by, bool* overflow) noexcept {
  for (int f = 0; f < 2; ++f) {
    const Family& fam = family_[f];
    const double cu = f == 0 ? c.x : c.y, cv = f == 0 ? c.y : c.x;
    const int k0 = std::max(0, line_floor((cv - r - fam.v0) * fam.inv_dv - 0.5));
    const int k1 = std::min(fam.lines - 1, line_ceil((cv + r - fam.v0) * fam.inv_dv - 0.5));
    for (int k = k0; k <= k1; ++k) {
      const double d = fam.v(k) - cv;
      if (std::abs(d) >= r) continue;
      const double w = std::sqrt(r * r - d * d);
      // The chord's ends on the circle: u = cu -+ sqrt(r^2 - (v - cv)^2), no drift.
      const GridBound lo{cu - w, cu, 0.0, -1.0, cv, cu, 0.0, 0.0};
      const GridBound hi{cu + w, cu, 0.0, 1.0, cv, cu, 0.0, 0.0};
      remove(f, k, cu - w, cu + w, lo, hi, by, overflow);
    }
  }
}

}  // namespace dexelmill
