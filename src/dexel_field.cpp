#include "dexelmill/dexel_field.hpp"

#include <algorithm>
#include <cmath>

namespace dexelmill {

void DexelField::setup(const WorkpieceParams& params, double tool_radius) {
  params_ = params;
  radius_ = tool_radius;
  capacity_ = params.capacity;
  for (auto* v : {&y_, &x_start_, &centre_y_, &drift_, &offset_, &before_x_start_,
                  &before_centre_y_, &before_drift_, &before_offset_, &angle_}) {
    v->clear();
    v->reserve(capacity_);
  }
  tooth_.clear();
  tooth_.reserve(capacity_);
  reset();
}

void DexelField::reset() noexcept {
  for (auto* v : {&y_, &x_start_, &centre_y_, &drift_, &offset_, &before_x_start_,
                  &before_centre_y_, &before_drift_, &before_offset_, &angle_}) {
    v->clear();
  }
  tooth_.clear();
  const int n = params_.initial_dexels;
  const double spacing = (params_.y_end - params_.y_begin) / n;
  for (int i = 0; i < n; ++i) {  // within the reserved capacity: no allocation
    y_.push_back(params_.y_begin + (i + 0.5) * spacing);
    x_start_.push_back(params_.x_begin);
    centre_y_.push_back(kUncut);
    drift_.push_back(0.0);
    offset_.push_back(0.0);
    before_x_start_.push_back(params_.x_begin);
    before_centre_y_.push_back(kUncut);
    before_drift_.push_back(0.0);
    before_offset_.push_back(0.0);
    angle_.push_back(-1e300);
    tooth_.push_back(-1);
  }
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

std::size_t DexelField::nearest(double y) const noexcept {
  if (y_.empty()) return 0;
  const std::size_t k =
      static_cast<std::size_t>(std::lower_bound(y_.begin(), y_.end(), y) - y_.begin());
  if (k == 0) return 0;
  if (k == y_.size()) return k - 1;
  return (y - y_[k - 1] <= y_[k] - y) ? k - 1 : k;
}

void DexelField::cut(std::size_t i, double x, double centre_y, double drift, Observer by) noexcept {
  if (!own_pass(i, by)) {  // a second cut in the same pass keeps the surface from before the pass
    before_x_start_[i] = x_start_[i];
    before_centre_y_[i] = centre_y_[i];
    before_drift_[i] = drift_[i];
    before_offset_[i] = offset_[i];
  }
  x_start_[i] = x < params_.x_end ? x : params_.x_end;
  centre_y_[i] = centre_y;
  drift_[i] = drift;
  offset_[i] = arc_offset(y_[i], centre_y);
  tooth_[i] = by.tooth;
  angle_[i] = by.angle;
}

bool DexelField::insert(double y, SurfacePoint now, SurfacePoint before, Observer by) noexcept {
  if (full()) return false;
  const auto k = std::lower_bound(y_.begin(), y_.end(), y) - y_.begin();
  // size() < capacity(): std::vector::insert does not reallocate.
  y_.insert(y_.begin() + k, y);
  x_start_.insert(x_start_.begin() + k, std::min(now.x_start, params_.x_end));
  centre_y_.insert(centre_y_.begin() + k, now.centre_y);
  drift_.insert(drift_.begin() + k, now.drift);
  offset_.insert(offset_.begin() + k, arc_offset(y, now.centre_y));
  before_x_start_.insert(before_x_start_.begin() + k, std::min(before.x_start, params_.x_end));
  before_centre_y_.insert(before_centre_y_.begin() + k, before.centre_y);
  before_drift_.insert(before_drift_.begin() + k, before.drift);
  before_offset_.insert(before_offset_.begin() + k, arc_offset(y, before.centre_y));
  angle_.insert(angle_.begin() + k, by.angle);
  tooth_.insert(tooth_.begin() + k, by.tooth);
  return true;
}

double DexelField::arc_offset(double y, double centre_y) const noexcept {
  if (std::isnan(centre_y)) return 0.0;
  const double d = y - centre_y;
  return std::sqrt(std::max(0.0, radius_ * radius_ - d * d));
}

SurfacePoint DexelField::surface(std::size_t i, Observer who, double* offset) const noexcept {
  if (own_pass(i, who)) {
    *offset = before_offset_[i];
    return {before_x_start_[i], before_centre_y_[i], before_drift_[i]};
  }
  *offset = offset_[i];
  return {x_start_[i], centre_y_[i], drift_[i]};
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

SurfacePoint DexelField::boundary_from(std::size_t k, double y, Observer who) const noexcept {
  constexpr double kNone = std::numeric_limits<double>::infinity();
  if (y < params_.y_begin || y > params_.y_end || y_.empty()) return {kNone, kUncut};
  if (k > 0 && k < y_.size()) {
    // Between two dexels, the usual case: both arcs, combined without data-dependent branches
    // (they would be mispredicted from tooth to tooth).
    SurfacePoint a, b;
    const bool va = arc_value(k - 1, y, who, &a);
    const bool vb = arc_value(k, y, who, &b);
    if (va || vb) {
      const bool take_b = vb && (!va || b.x_start > a.x_start);
      return take_b ? b : a;
    }
    double unused = 0.0;
    return surface(nearest(y), who, &unused);
  }
  SurfacePoint p;
  const std::size_t i = k == 0 ? 0 : k - 1;  // beyond the first or the last dexel
  if (arc_value(i, y, who, &p)) return p;
  double unused = 0.0;
  return surface(i, who, &unused);
}

// The boundary at y along the arc recorded by dexel i, as `who` sees it; false where that arc does
// not reach y. Written with selects rather than branches.
bool DexelField::arc_value(std::size_t i, double y, Observer who, SurfacePoint* out) const noexcept {
  const bool own = own_pass(i, who);
  const double xs = own ? before_x_start_[i] : x_start_[i];
  const double cy = own ? before_centre_y_[i] : centre_y_[i];
  const double drift = own ? before_drift_[i] : drift_[i];
  const double ci = own ? before_offset_[i] : offset_[i];
  const double r2 = radius_ * radius_;
  const double dy = y - cy;
  const double dyi = y_[i] - cy;
  const double d2 = r2 - dy * dy;  // NaN for the flat face (cy = NaN)
  const double c = std::sqrt(d2 > 0.0 ? d2 : 0.0);
  // Front branch x = T_x + R cos(psi); psi - psi_i ~ sin(psi - psi_i) = (dy ci - c dyi) / R^2.
  const double arc = xs + (c - ci) + drift * (dy * ci - c * dyi) / r2;
  const bool flat = std::isnan(cy);
  const bool empty = xs >= params_.x_end;
  out->x_start = empty ? params_.x_end : (flat ? xs : arc);
  out->centre_y = cy;
  out->drift = drift;
  return empty || flat || d2 >= 0.0;
}

}  // namespace dexelmill
