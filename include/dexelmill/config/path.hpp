// A tool path as the machine runs it: straight feeds, circular arcs in the XY plane, rapid moves
// and dwells, each at its own feed, spindle speed and depth of cut, one after another at the
// programmed speed (no acceleration: the offline twin of a CNC with ideal axes). It turns time
// into the commanded Input of Simulator::update. Built once (it allocates its segment list);
// sampling it does not allocate.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "dexelmill/geometry.hpp"
#include "dexelmill/io.hpp"

namespace dexelmill {

struct PathSegment {
  enum class Kind { feed, arc, rapid, dwell };
  Kind kind = Kind::feed;
  Vec2 to{};            // m, tool centre at the end
  Vec2 centre{};        // m, arc centre (arc)
  int turn = 1;         // arc: +1 counter-clockwise (G3), -1 clockwise (G2), seen from +z
  double speed = 0.0;   // m/s along the path (feed or rapid); dwell: unused
  double dwell = 0.0;   // s (dwell)
  double rpm = 0.0;     // rev/min during the segment
  double depth_end = 0.0;  // m, depth of cut at the end; it changes linearly from the start's
  double dz = 0.0;      // m, the tool's travel in z along the segment: the feed is along the
                        // whole 3D path (a plunge takes time, a helix is longer than its arc)
  int line = 0;         // where it comes from: G-code line or [[path.segment]] number (1-based)
  bool adaptive_feed = false;  // after M52 P1: the adaptive feed (run --control) scales it
};

// LinuxCNC's tolerance for an arc's end off the start's circle: the larger of its defaults
// (CENTER_ARC_RADIUS_TOLERANCE_INCH, 2 * 0.001 * sqrt(2) in; the mm default is 28 um), or 0.1 % of
// the radius (its SPIRAL_RELATIVE_TOLERANCE).
inline constexpr double kArcRadiusTolerance = 2.0 * 0.001 * 1.4142135623730951 * 0.0254;  // m
inline constexpr double kArcRadiusRelativeTolerance = 1e-3;

class Path {
 public:
  // Appends a segment starting where the last one ended (or at `start`). Throws ConfigError for
  // a segment that cannot be run: a non-positive speed, a degenerate arc, an arc whose end is
  // off the start's circle beyond LinuxCNC's tolerance (within it, the arc is a spiral from the
  // start's radius to the end's, linear in the angle, as LinuxCNC moves it).
  void set_start(Vec2 start, double depth, double rpm);
  void add(const PathSegment& segment);

  bool empty() const noexcept { return segments_.empty(); }
  std::size_t size() const noexcept { return segments_.size(); }
  const PathSegment& segment(std::size_t i) const noexcept { return segments_[i]; }
  double duration() const noexcept { return t_end_.empty() ? 0.0 : t_end_.back(); }
  // Segment running at time t (the last one after the end).
  std::size_t segment_at(double t) const noexcept;
  // Commanded tool centre, spindle speed and depth at time t (clamped to [0, duration]).
  Input at(double t) const noexcept;
  Vec2 start() const noexcept { return start_; }
  double start_depth() const noexcept { return start_depth_; }
  double start_rpm() const noexcept { return start_rpm_; }
  // Where segment i starts, its depth of cut there, and its start and end times (s).
  Vec2 from(std::size_t i) const noexcept { return geometry_[i].from; }
  double depth_from(std::size_t i) const noexcept { return geometry_[i].depth0; }
  double t_begin(std::size_t i) const noexcept { return i == 0 ? 0.0 : t_end_[i - 1]; }
  double t_end(std::size_t i) const noexcept { return t_end_[i]; }

 private:
  struct Geometry {
    Vec2 from{};
    double length = 0.0;     // m along the path
    double radius = 0.0;     // arc: at the start
    double radius1 = 0.0;    // arc: at the end (a spiral when it differs)
    double angle0 = 0.0;     // arc: start angle about the centre (rad)
    double sweep = 0.0;      // arc: signed angle swept (rad)
    double depth0 = 0.0;     // depth at the start
  };
  Vec2 start_{};
  double start_depth_ = 0.0;
  double start_rpm_ = 0.0;
  std::vector<PathSegment> segments_;
  std::vector<Geometry> geometry_;
  std::vector<double> t_end_;  // s, end time of each segment
};

}  // namespace dexelmill
