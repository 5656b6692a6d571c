#include "dexelmill/config/path.hpp"
#include "dexelmill/error.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>

namespace dexelmill {

namespace {
constexpr double kTwoPi = 2.0 * kPi;
std::string where(const PathSegment& s) { return s.line > 0 ? fmt::format(" (line {})", s.line) : std::string(); }
}  // namespace

void Path::set_start(Vec2 start, double depth, double rpm) {
  start_ = start;
  start_depth_ = depth;
  start_rpm_ = rpm;
  segments_.clear();
  geometry_.clear();
  t_end_.clear();
}

void Path::add(const PathSegment& s) {
  Geometry g;
  g.from = segments_.empty() ? start_ : segments_.back().to;
  g.depth0 = segments_.empty() ? start_depth_ : segments_.back().depth_end;
  double duration = 0.0;
  if (!(std::isfinite(s.to.x) && std::isfinite(s.to.y) && std::isfinite(s.depth_end) && std::isfinite(s.rpm))) {
    throw ConfigError(fmt::format("path segment{}: non-finite end point, depth or speed", where(s)));
  }
  switch (s.kind) {
    case PathSegment::Kind::dwell:
      if (!(s.dwell >= 0.0 && s.dwell <= 1e5)) {
        throw ConfigError(fmt::format("path segment{}: dwell = {} s is out of range: allowed [0, 1e5] s", where(s), s.dwell));
      }
      duration = s.dwell;
      break;
    case PathSegment::Kind::feed:
    case PathSegment::Kind::rapid:
      g.length = std::hypot(norm(s.to - g.from), s.dz);
      break;
    case PathSegment::Kind::arc: {
      const double r0 = norm(g.from - s.centre), r1 = norm(s.to - s.centre);
      if (!(r0 > 0.0 && r1 > 0.0)) {
        throw ConfigError(fmt::format("path segment{}: an arc needs a radius: its start or end lies on its centre", where(s)));
      }
      // LinuxCNC accepts an end off the start's circle (rounded words: CAM posts write three
      // decimals) and moves on a spiral whose radius changes linearly with the angle; so does
      // the path, within the larger of LinuxCNC's default tolerances (its [RS274NGC]
      // CENTER_ARC_RADIUS_TOLERANCE_INCH = 2 * 0.001 * sqrt(2) in = 72 um, or 0.1 % of the radius).
      if (std::abs(r1 - r0) > std::max(kArcRadiusTolerance, kArcRadiusRelativeTolerance * r0)) {
        throw ConfigError(fmt::format(
            "path segment{}: the arc's end is not on its circle: {:.9g} m from the centre, the start {:.9g} m "
            "(allowed: {:.3g} m or {:g} of the radius, LinuxCNC's tolerance)",
            where(s), r1, r0, kArcRadiusTolerance, kArcRadiusRelativeTolerance));
      }
      g.radius = r0;
      g.radius1 = r1;
      g.angle0 = std::atan2(g.from.y - s.centre.y, g.from.x - s.centre.x);
      double sweep = std::atan2(s.to.y - s.centre.y, s.to.x - s.centre.x) - g.angle0;
      if (s.turn > 0) {
        while (sweep <= 1e-12) sweep += kTwoPi;  // counter-clockwise, a full circle when closed
      } else {
        while (sweep >= -1e-12) sweep -= kTwoPi;
      }
      g.sweep = sweep;
      // A spiral's length to first order in (r1 - r0) / r0 <= 1e-3: the mean radius times the
      // angle (the neglected term is below 1e-6 of the length).
      g.length = std::hypot(0.5 * (r0 + r1) * sweep, s.dz);
      break;
    }
  }
  if (s.kind != PathSegment::Kind::dwell && g.length > 0.0) {
    if (!(s.speed > 0.0 && s.speed <= 100.0)) {
      throw ConfigError(fmt::format("path segment{}: speed {} m/s is out of range: allowed (0, 100] m/s", where(s), s.speed));
    }
    duration = g.length / s.speed;
  }
  segments_.push_back(s);
  geometry_.push_back(g);
  t_end_.push_back((t_end_.empty() ? 0.0 : t_end_.back()) + duration);
}

std::size_t Path::segment_at(double t) const noexcept {
  if (t_end_.empty()) return 0;
  const auto it = std::upper_bound(t_end_.begin(), t_end_.end(), t);
  return std::min(static_cast<std::size_t>(it - t_end_.begin()), t_end_.size() - 1);
}

Input Path::at(double t) const noexcept {
  if (segments_.empty()) return {start_.x, start_.y, start_rpm_, start_depth_};
  t = std::clamp(t, 0.0, duration());
  const std::size_t i = segment_at(t);
  const PathSegment& s = segments_[i];
  const Geometry& g = geometry_[i];
  const double t0 = i == 0 ? 0.0 : t_end_[i - 1];
  const double span = t_end_[i] - t0;
  const double w = span > 0.0 ? std::clamp((t - t0) / span, 0.0, 1.0) : 1.0;
  Vec2 p = s.to;
  if (w < 1.0) {
    switch (s.kind) {
      case PathSegment::Kind::dwell: p = g.from; break;
      case PathSegment::Kind::feed:
      case PathSegment::Kind::rapid: p = g.from + w * (s.to - g.from); break;
      case PathSegment::Kind::arc: {
        const double a = g.angle0 + w * g.sweep;
        p = s.centre + (g.radius + w * (g.radius1 - g.radius)) * Vec2{std::cos(a), std::sin(a)};
        break;
      }
    }
  }
  return {p.x, p.y, s.rpm, g.depth0 + w * (s.depth_end - g.depth0)};
}

}  // namespace dexelmill
