#include "dexelmill/validation/baseline.hpp"

#include <algorithm>
#include <cmath>

#include "dexelmill/force_law.hpp"

namespace dexelmill::analysis {

BaselineSimulator::BaselineSimulator(const Scenario& sc) : sc_(sc) {
  const WorkpieceParams& w = sc.model.workpiece;
  y_.reserve(w.capacity);
  x_start_.reserve(w.capacity);
  const double spacing = (w.y_end - w.y_begin) / w.initial_dexels;
  for (int i = 0; i < w.initial_dexels; ++i) {
    y_.push_back(w.y_begin + (i + 0.5) * spacing);
    x_start_.push_back(w.x_begin);
  }
  edge_prev_.resize(sc.model.tool.teeth);
  chip_prev_.assign(sc.model.tool.teeth, 0.0);
}

double BaselineSimulator::boundary(double y) const noexcept {
  const auto it = std::lower_bound(y_.begin(), y_.end(), y);
  if (it == y_.begin()) return x_start_.front();
  if (it == y_.end()) return x_start_.back();
  const std::size_t k = static_cast<std::size_t>(it - y_.begin());
  const double w = (y - y_[k - 1]) / (y_[k] - y_[k - 1]);
  return x_start_[k - 1] + w * (x_start_[k] - x_start_[k - 1]);
}

Vec2 BaselineSimulator::step(Vec2 u) noexcept {
  const int teeth = sc_.model.tool.teeth;
  const double r = sc_.model.tool.radius, tol = sc_.model.tolerance;
  const double x_end = sc_.model.workpiece.x_end;
  auto edge = [&](int j) {
    const double phi = theta_ + sc_.model.tool.start_angle + 2.0 * kPi * j / teeth;
    return Vec2{u.x + r * std::cos(phi), u.y + r * std::sin(phi)};
  };
  if (!placed_) {
    for (int j = 0; j < teeth; ++j) edge_prev_[j] = edge(j);
    placed_ = true;
    return {};
  }
  theta_ += sc_.rpm * 2.0 * kPi / 60.0 * sc_.model.dt;
  Vec2 force{};
  for (int j = 0; j < teeth; ++j) {
    const Vec2 e0 = edge_prev_[j], e1 = edge(j);
    const auto lo = std::lower_bound(y_.begin(), y_.end(), std::min(e0.y, e1.y) - tol);
    const auto hi = std::upper_bound(y_.begin(), y_.end(), std::max(e0.y, e1.y) + tol);
    double sum = 0.0;
    int count = 0;
    for (auto it = lo; it != hi; ++it) {
      const std::size_t i = static_cast<std::size_t>(it - y_.begin());
      const LineIntersection hit = intersect_lines({x_start_[i], y_[i]}, {x_end, y_[i]}, e0, e1, tol);
      if (hit.kind != LineIntersection::Kind::crossing || hit.mu < 0.0 || hit.mu > 1.0) continue;
      const double cx = x_start_[i] + hit.lambda * (x_end - x_start_[i]);
      if (cx <= x_start_[i] + tol) continue;
      const Vec2 radial{cx - u.x, y_[i] - u.y};
      sum += std::abs(radial.x * (std::min(cx, x_end) - x_start_[i])) / norm(radial);
      x_start_[i] = std::min(cx, x_end);
      ++count;
    }
    double chip = 0.0;
    if (count > 0) {
      chip = sum / count;
    } else if (e1.x > boundary(e1.y) + tol && e1.y > sc_.model.workpiece.y_begin &&
               e1.y < sc_.model.workpiece.y_end && y_.size() < y_.capacity()) {
      const auto at = std::lower_bound(y_.begin(), y_.end(), e1.y);
      const std::size_t k = static_cast<std::size_t>(at - y_.begin());
      y_.insert(at, e1.y);
      x_start_.insert(x_start_.begin() + static_cast<std::ptrdiff_t>(k), std::min(e1.x, x_end));
      chip = chip_prev_[j];
    }
    chip_prev_[j] = chip;
    edge_prev_[j] = e1;
    const Vec2 dir{(e1.x - u.x) / r, (e1.y - u.y) / r};
    force = force + to_xy(dir, tooth_force(sc_.model.cutting, sc_.depth, chip));
  }
  return force;
}

}  // namespace dexelmill::analysis
