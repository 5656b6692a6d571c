#include "dexelmill/dexel_field.hpp"

#include <algorithm>
#include <cmath>

namespace dexelmill {

void DexelField::setup(const WorkpieceParams& params, double tool_radius) {
  params_ = params;
  r2_ = tool_radius * tool_radius;
  inv_r2_ = 1.0 / r2_;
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

DexelRange DexelField::range(double lo, double hi) const noexcept {
  const auto first = std::lower_bound(y_.begin(), y_.end(), lo);
  const auto last = std::upper_bound(first, y_.end(), hi);
  return {static_cast<std::size_t>(first - y_.begin()), static_cast<std::size_t>(last - y_.begin())};
}

std::size_t DexelField::upper_bound(double y, std::size_t hint) const noexcept {
  return bound<true>(y, hint);
}

DexelRange DexelField::range(double lo, double hi, std::size_t* hint) const noexcept {
  const std::size_t b = lower_bound(lo, *hint);
  *hint = b;
  return {b, std::max(b, upper_bound(hi, b))};
}

std::size_t DexelField::nearest(double y) const noexcept {
  if (y_.empty()) return 0;
  const std::size_t k = search(y);
  if (k == 0) return 0;
  if (k == y_.size()) return k - 1;
  return (y - y_[k - 1] <= y_[k] - y) ? k - 1 : k;
}

void DexelField::cut(std::size_t i, double x, double centre_y, double drift, Observer by) noexcept {
  cut(i, x, centre_y, drift, arc_offset(y_[i], centre_y), by);
}

bool DexelField::insert(double y, SurfacePoint now, SurfacePoint before, Observer by) noexcept {
  if (full()) return false;
  const auto k = static_cast<std::ptrdiff_t>(search(y));
  // size() < capacity(): std::vector::insert does not reallocate.
  y_.insert(y_.begin() + k, y);
  const Record r{make_surface(y, now.x_start, now.centre_y, now.drift, arc_offset(y, now.centre_y)),
                 make_surface(y, before.x_start, before.centre_y, before.drift,
                              arc_offset(y, before.centre_y))};
  record_.insert(record_.begin() + k, r);
  owner_.insert(owner_.begin() + k, Owner{by.angle, by.tooth});
  return true;
}

DexelField::DiscContact DexelField::contact(double cx, double cy, double r) const noexcept {
  DiscContact c;
  const DexelRange under = range(cy - r, cy + r);
  for (std::size_t i = under.begin; i < under.end; ++i) {
    const double xs = x_start(i);
    if (xs >= params_.x_end) continue;  // empty
    const double dy = y_[i] - cy;
    const double w = std::sqrt(std::max(0.0, r * r - dy * dy));
    if (w <= 0.0) continue;
    c.overlap = std::max(c.overlap, std::min(cx + w, params_.x_end) - std::max(cx - w, xs));
    c.ahead_by = std::max(c.ahead_by, cx + w - xs);
  }
  return c;
}

double DexelField::area() const noexcept {
  const std::size_t n = y_.size();
  if (n == 0) return 0.0;
  constexpr int kPoints = 16;
  const Observer everyone{-2, 0.0};  // no tooth: every dexel as it is now
  double a = 0.0;
  // Gaps: [y_begin, y_0], [y_0, y_1], ..., [y_{n-1}, y_end]; k = lower_bound of the gap's points.
  for (std::size_t g = 0; g <= n; ++g) {
    const double lo = g == 0 ? params_.y_begin : y_[g - 1];
    const double hi = g == n ? params_.y_end : y_[g];
    const double h = (hi - lo) / kPoints;
    if (!(h > 0.0)) continue;
    for (int p = 0; p < kPoints; ++p) {
      const double y = lo + (p + 0.5) * h;
      const double x = boundary_from(g, y, everyone).x_start;
      a += std::max(0.0, params_.x_end - std::min(x, params_.x_end)) * h;
    }
  }
  return a;
}

double DexelField::arc_offset(double y, double centre_y) const noexcept {
  if (std::isnan(centre_y)) return 0.0;
  const double d = y - centre_y;
  return std::sqrt(std::max(0.0, r2_ - d * d));
}

SurfacePoint DexelField::boundary_at(double y, Observer who) const noexcept {
  return boundary_from(search(y), y, who);
}

SurfacePoint DexelField::boundary_at(double y, Observer who, std::size_t* hint) const noexcept {
  *hint = lower_bound(y, *hint);
  return boundary_from(*hint, y, who);
}

}  // namespace dexelmill
