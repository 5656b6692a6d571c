#include "dexelmill/dexel_field.hpp"

#include <algorithm>
#include <cmath>

namespace dexelmill {

void DexelField::setup(const WorkpieceParams& params, double tool_radius) {
  params_ = params;
  radius_ = tool_radius;
  r2_ = tool_radius * tool_radius;
  capacity_ = params.capacity;
  y_.clear();
  record_.clear();
  owner_.clear();
  y_.reserve(capacity_);
  record_.reserve(capacity_);
  owner_.reserve(capacity_);
  reset();
}

void DexelField::reset() noexcept {
  y_.clear();
  record_.clear();
  owner_.clear();
  const int n = params_.initial_dexels;
  const double spacing = (params_.y_end - params_.y_begin) / n;
  for (int i = 0; i < n; ++i) {  // within the reserved capacity: no allocation
    const double y = params_.y_begin + (i + 0.5) * spacing;
    const Surface face = make_surface(y, params_.x_begin, kUncut, 0.0, 0.0);
    y_.push_back(y);
    record_.push_back({face, face});
    owner_.push_back({});
  }
}

DexelField::Surface DexelField::make_surface(double y, double x, double centre_y, double drift,
                                             double offset) const noexcept {
  Surface s;
  s.x_start = x < params_.x_end ? x : params_.x_end;
  s.centre_y = centre_y;
  s.drift = drift;
  s.pivot = y;
  if (s.x_start >= params_.x_end || std::isnan(centre_y)) {
    s.base = s.x_start;  // an empty dexel (x_end) or the flat face: the same x everywhere
    return s;
  }
  const double dyi = y - centre_y;
  s.base = s.x_start - offset;
  s.gain = 1.0 - drift * dyi / r2_;
  s.slope = drift * offset / r2_;
  s.pivot = centre_y;
  s.reach2 = r2_;
  return s;
}

DexelRange DexelField::range(double lo, double hi) const noexcept {
  const auto first = std::lower_bound(y_.begin(), y_.end(), lo);
  const auto last = std::upper_bound(first, y_.end(), hi);
  return {static_cast<std::size_t>(first - y_.begin()), static_cast<std::size_t>(last - y_.begin())};
}

// First index i with y_[i] >= y (lower) or y_[i] > y (upper): walk a few dexels from the hint
// (an edge moves little between steps), else fall back to a binary search.
std::size_t DexelField::lower_bound(double y, std::size_t k) const noexcept {
  const std::size_t n = y_.size();
  const double* v = y_.data();
  if (k > n) k = n;
  for (int walk = 0; walk < 8; ++walk) {
    if (k > 0 && v[k - 1] >= y) {
      --k;
    } else if (k < n && v[k] < y) {
      ++k;
    } else {
      return k;
    }
  }
  return static_cast<std::size_t>(std::lower_bound(v, v + n, y) - v);
}

std::size_t DexelField::upper_bound(double y, std::size_t k) const noexcept {
  const std::size_t n = y_.size();
  const double* v = y_.data();
  if (k > n) k = n;
  for (int walk = 0; walk < 8; ++walk) {
    if (k > 0 && v[k - 1] > y) {
      --k;
    } else if (k < n && v[k] <= y) {
      ++k;
    } else {
      return k;
    }
  }
  return static_cast<std::size_t>(std::upper_bound(v, v + n, y) - v);
}

DexelRange DexelField::range(double lo, double hi, std::size_t* hint) const noexcept {
  const std::size_t b = lower_bound(lo, *hint);
  *hint = b;
  return {b, std::max(b, upper_bound(hi, b))};
}

DexelRange DexelField::sweep(double y0, double y1, double tol, std::size_t* hint) const noexcept {
  const std::size_t n = y_.size();
  const double* v = y_.data();
  const std::size_t h = lower_bound(y0, *hint);
  std::size_t b = h, e = h, k = h;
  if (y1 >= y0) {  // upwards: the result and lower_bound(y1) lie above h
    while (b > 0 && v[b - 1] >= y0 - tol) --b;
    while (e < n && v[e] <= y1 + tol) ++e;
    k = e;  // every index from e on has y > y1 + tol
    while (k > h && v[k - 1] >= y1) --k;
  } else {         // downwards
    while (e < n && v[e] <= y0 + tol) ++e;
    while (b > 0 && v[b - 1] >= y1 - tol) --b;
    k = b;  // every index below b has y < y1 - tol
    while (k < h && v[k] < y1) ++k;
  }
  *hint = k;
  return {b, e};
}

std::size_t DexelField::nearest(double y) const noexcept {
  if (y_.empty()) return 0;
  const std::size_t k =
      static_cast<std::size_t>(std::lower_bound(y_.begin(), y_.end(), y) - y_.begin());
  if (k == 0) return 0;
  if (k == y_.size()) return k - 1;
  return (y - y_[k - 1] <= y_[k] - y) ? k - 1 : k;
}

void DexelField::cut(std::size_t i, double x, double centre_y, double drift, Observer by) noexcept {
  cut(i, x, centre_y, drift, arc_offset(y_[i], centre_y), by);
}

void DexelField::cut(std::size_t i, double x, double centre_y, double drift, double offset,
                     Observer by) noexcept {
  Record& r = record_[i];
  Owner& o = owner_[i];
  const bool own = o.tooth == by.tooth && by.angle - o.angle < kHalfTurn;
  if (!own) r.before = r.now;  // a second cut in the same pass keeps the surface from before it
  r.now = make_surface(y_[i], x, centre_y, drift, offset);
  o.tooth = by.tooth;
  o.angle = by.angle;
}

bool DexelField::insert(double y, SurfacePoint now, SurfacePoint before, Observer by) noexcept {
  if (full()) return false;
  const auto k = std::lower_bound(y_.begin(), y_.end(), y) - y_.begin();
  // size() < capacity(): std::vector::insert does not reallocate.
  y_.insert(y_.begin() + k, y);
  const Record r{make_surface(y, now.x_start, now.centre_y, now.drift, arc_offset(y, now.centre_y)),
                 make_surface(y, before.x_start, before.centre_y, before.drift,
                              arc_offset(y, before.centre_y))};
  record_.insert(record_.begin() + k, r);
  owner_.insert(owner_.begin() + k, Owner{by.angle, by.tooth});
  return true;
}

double DexelField::arc_offset(double y, double centre_y) const noexcept {
  if (std::isnan(centre_y)) return 0.0;
  const double d = y - centre_y;
  return std::sqrt(std::max(0.0, r2_ - d * d));
}

SurfacePoint DexelField::boundary_at(double y, Observer who) const noexcept {
  const std::size_t k =
      static_cast<std::size_t>(std::lower_bound(y_.begin(), y_.end(), y) - y_.begin());
  return boundary_from(k, y, who);
}

SurfacePoint DexelField::boundary_at(double y, Observer who, std::size_t* hint) const noexcept {
  *hint = lower_bound(y, *hint);
  return boundary_from(*hint, y, who);
}

namespace {
// The value of a recorded surface at y, and whether the surface reaches y.
template <class S>
inline double surface_value(const S& s, double y, double r2, bool* valid) noexcept {
  const double dy = y - s.pivot;
  const double t = dy * dy;
  const double d2 = r2 - t;
  *valid = t <= s.reach2;
  return s.base + s.gain * std::sqrt(d2 > 0.0 ? d2 : 0.0) + s.slope * dy;
}
}  // namespace

SurfacePoint DexelField::boundary_from(std::size_t k, double y, Observer who) const noexcept {
  constexpr double kNone = std::numeric_limits<double>::infinity();
  const std::size_t n = y_.size();
  if (y < params_.y_begin || y > params_.y_end || n == 0) return {kNone, kUncut};
  if (k > 0 && k < n) {
    // Between two dexels, the usual case: both arcs, combined without data-dependent branches
    // (they would be mispredicted from tooth to tooth).
    const Surface& a = seen_by(k - 1, who);
    const Surface& b = seen_by(k, who);
    bool va = false, vb = false;
    const double xa = surface_value(a, y, r2_, &va);
    const double xb = surface_value(b, y, r2_, &vb);
    if (va || vb) {
      const bool take_b = vb && (!va || xb > xa);
      const Surface& s = take_b ? b : a;
      return {take_b ? xb : xa, s.centre_y, s.drift};
    }
    const Surface& s = seen_by(nearest(y), who);
    return {s.x_start, s.centre_y, s.drift};
  }
  const std::size_t i = k == 0 ? 0 : k - 1;  // beyond the first or the last dexel
  const Surface& s = seen_by(i, who);
  bool valid = false;
  const double x = surface_value(s, y, r2_, &valid);
  return {valid ? x : s.x_start, s.centre_y, s.drift};
}

}  // namespace dexelmill
