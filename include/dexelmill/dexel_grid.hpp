// The general workpiece: two families of straight dexels on a uniform grid, lines along x (at
// fixed y) and lines along y (at fixed x), each holding up to `intervals` material intervals.
// Any planar outline with holes, a tool entering from any side, a dexel split by a slot, islands
// and a second pass over cut material are all sets of intervals. Memory is fixed at set-up.
//
// In a family, u is the coordinate along a line and v the one across (family 0: u = x, v = y;
// family 1: u = y, v = x); line k lies at v = v0 + (k + 1/2) dv.
//
// Every interval end records the surface that made it, so that the boundary can be evaluated
// between the lines (docs/paper-notes.md item 4 for the single-interval field):
//   u(v) = base + side sqrt(R^2 - (v - centre)^2) + slope v       (side = +1 or -1: an arc),
//   u(v) = base + slope v                                          (side = 0: a straight edge),
// an arc where a tooth's circle made it (slope carries the circle to the trochoid to first order),
// a straight edge for the original outline (its slope) and for the end a cut leaves inside the
// tool disc.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <numbers>
#include <vector>

#include "dexelmill/dexel_field.hpp"
#include "dexelmill/geometry.hpp"
#include "dexelmill/outline.hpp"
#include "dexelmill/workpiece.hpp"

namespace dexelmill {

// A fractional line index to an int, floor or ceil, held within +-1e9 first (NaN to -1e9): a
// degenerate extent or position (a workpiece 1e-109 m wide) makes the index overflow an int, which
// the callers then clamp to their lines.
inline double line_index_held(double x) noexcept { return x > 1e9 ? 1e9 : (x > -1e9 ? x : -1e9); }
inline int line_floor(double x) noexcept { return static_cast<int>(std::floor(line_index_held(x))); }
inline int line_ceil(double x) noexcept { return static_cast<int>(std::ceil(line_index_held(x))); }

// The default spacing of the lines (workpiece.spacing): the tool radius over this.
inline constexpr double kDefaultSpacingPerRadius = 50.0;

namespace edge {
struct Piece;  // src/edge_sweep.hpp
}

struct GridBound {
  double u = 0.0;  // on its line
  double base = 0.0, slope = 0.0, side = 0.0, centre = 0.0;
  // An arc's cut: the tool centre's along-coordinate then (its across-coordinate is `centre`)
  // and the centre's motion per radian of spindle turn (m/rad), along and across.
  double centre_u = 0.0, drift_u = 0.0, drift_v = 0.0;
  // The recorded surface at lateral position v (where an arc does not reach v: the line's u).
  double at(double v, double r2) const noexcept {
    if (side == 0.0) return base + slope * v;
    const double d = v - centre;
    const double q = r2 - d * d;
    return q >= 0.0 ? base + side * std::sqrt(q) + slope * v : u;
  }
  // d u / d v of the recorded surface at v.
  double derivative(double v, double r2) const noexcept {
    if (side == 0.0) return slope;
    const double d = v - centre;
    const double q = r2 - d * d;
    return q > 0.0 ? slope - side * d / std::sqrt(q) : 0.0;
  }
  // The state before a cut that split an interval: the material ran through; nothing recorded.
  static GridBound unknown() noexcept {
    GridBound b;
    b.side = std::numeric_limits<double>::quiet_NaN();
    return b;
  }
  bool is_unknown() const noexcept { return side != side; }
  static GridBound straight(double u, double v, double slope) noexcept {
    return {u, u - slope * v, slope, 0.0, 0.0, 0.0, 0.0, 0.0};
  }
};

// Who made an interval end, for the tooth's own-pass rule (as in DexelField).
struct GridOwner {
  double angle = -1e300;
  std::int32_t tooth = -1;
};

class DexelGrid {
 public:
  // A cut drops what it would leave of an interval shorter than this fraction of the spacing
  // (5 um at 0.1 mm): a sliver's area is below 5e-3 of a line's strip per unit length.
  static constexpr double kMinPieceOfSpacing = 0.05;
  struct Interval {
    GridBound lo, hi;            // lo.u < hi.u
    GridBound lo_prev, hi_prev;  // each end before the pass that last moved it
    GridOwner lo_owner, hi_owner;
  };
  struct Family {
    double v0 = 0.0, dv = 1.0, inv_dv = 1.0;
    int lines = 0;
    double v(int k) const noexcept { return v0 + (k + 0.5) * dv; }
  };

  // Lines at `spacing` (m) over the outline's bounding box, `intervals` slots per line. Throws
  // ConfigError when a line of the outline needs more intervals than that. tolerance: the
  // model's (m), for the cutting kernels.
  void setup(const Outline& outline, double spacing, int intervals, double tool_radius, int teeth = 1,
             double tolerance = 1e-9);
  // The initial material of another outline of the same extent (the mirrored one, when the
  // spindle's first turn decides the frame) into the buffers set up, and reset() to it; no
  // allocation. false (nothing usable) when the outline needs other sizes than the set-up's.
  bool rebuild(const Outline& outline) noexcept;

  // ---- as a Workpiece (workpiece.hpp); the kernels are in src/dexel_grid_sweep.cpp ----
  // The tooth's tip removes material where it crosses a line of either family; returns the chip
  // at the tip (flag::intervals_exhausted in the report when a split found no free slot).
  double cut(const StepContext& ctx, const ToothSweep& t, double held_chip, CutReport* report) noexcept;
  double chip_before(Vec2 tcp, Vec2 e0, Vec2 e, Vec2 dir, Observer me) const noexcept {
    return chip(tcp, e0, e, dir, me, true);
  }
  double entry_reach(Vec2 c, double r) const noexcept { return overlap(c, r); }
  double overlap(Vec2 c, double r) const noexcept;
  std::size_t dexel_count() const noexcept { return lines(); }
  void place() noexcept {}  // nothing kept between placements beyond the material
  void reset() noexcept;
  // The material into / from a state buffer (Simulator::save_state); the same set-up on both sides.
  void save(StateWriter& w) const noexcept {
    for (int f = 0; f < 2; ++f) {
      w.vector(count_[f]);
      w.vector(slot_[f]);
      w.vector(crossing_[f]);
    }
    w.vector(passage_);
  }
  void load(StateReader& r) noexcept {
    for (int f = 0; f < 2; ++f) {
      r.vector(count_[f]);
      r.vector(slot_[f]);
      r.vector(crossing_[f]);
    }
    r.vector(passage_);
  }
  std::size_t max_state_bytes() const noexcept {
    std::size_t n = sizeof(std::uint64_t) + passage_.size() * sizeof(Passage);
    for (int f = 0; f < 2; ++f) {
      n += 3 * sizeof(std::uint64_t) + count_[f].size() + slot_[f].size() * sizeof(Interval) +
           crossing_[f].size() * sizeof(Crossing);
    }
    return n;
  }
  // The material of another grid of the same set-up (equal sizes: no allocation).
  void copy_state_from(const DexelGrid& o) noexcept {
    for (int f = 0; f < 2; ++f) {
      count_[f] = o.count_[f];
      slot_[f] = o.slot_[f];
      crossing_[f] = o.crossing_[f];
    }
    passage_ = o.passage_;
  }

  const Family& family(int f) const noexcept { return family_[f]; }
  int count(int f, int line) const noexcept { return count_[f][line]; }
  const Interval& interval(int f, int line, int i) const noexcept { return slot_[f][line * k_ + i]; }
  std::size_t lines() const noexcept { return static_cast<std::size_t>(family_[0].lines + family_[1].lines); }
  std::size_t bytes() const noexcept;
  static constexpr std::size_t bytes_per_interval() noexcept { return sizeof(Interval); }

  // Removes the disc (centre c, radius r) from every line of both families, its chords' ends
  // recorded as arcs of that circle (the tool's end face clearing a layer on a ramp). Sets
  // *overflow as remove() does.
  void clear_disc(Vec2 c, double r, Observer by, bool* overflow) noexcept;
  // Whether line `line` of family f holds material somewhere in (a, b).
  bool material_between(int f, int line, double a, double b) const noexcept {
    const Interval* s = &slot_[f][static_cast<std::size_t>(line) * k_];
    for (int i = 0, n = count_[f][line]; i < n; ++i) {
      if (s[i].hi.u > a && s[i].lo.u < b) return true;
    }
    return false;
  }
  // Removes [a, b] (a < b) from line `line` of family f; the new ends take the records at_a and
  // at_b. Returns whether material was removed; sets *overflow when a split found no free slot
  // (the material is then left as it was).
  bool remove(int f, int line, double a, double b, const GridBound& at_a, const GridBound& at_b,
              Observer by, bool* overflow) noexcept;

  // The material the tooth `who` meets at lateral position v of family f, as line `line` records
  // it around along-position u: the interval whose reconstructed ends at v enclose u (material,
  // with the ends and their slopes d u / d v), none (air), or, seen as before `who`'s pass, an
  // interval this pass split (unknown: the line then says nothing).
  struct Span {
    double lo = 0.0, hi = 0.0;
    double lo_slope = 0.0, hi_slope = 0.0;
    const GridBound* lo_bound = nullptr;
    const GridBound* hi_bound = nullptr;
  };
  enum class Seen { air, material, unknown };
  Seen material_at(int f, int line, double u, double v, Observer who, bool as_before, Span* s) const noexcept;

  // The last crossing of line `line` by tooth `tooth`: its record and the spindle angle then
  // (-infinity: none since reset).
  struct Crossing {
    GridBound bound;
    double angle = -std::numeric_limits<double>::infinity();
  };
  Crossing& last_crossing(int f, int line, int tooth) noexcept {
    return crossing_[f][static_cast<std::size_t>(line) * teeth_ + tooth];
  }

  // Where the blades last pointed: for each of kPassageBins directions (bins of a pseudo-angle,
  // the octant's ratio, no arcsine), the tool centre when a tooth's blade last passed it and
  // the spindle angle then (-infinity: none since reset). A blade sweeps everything between the
  // centre and its tip, so the chip at a tip can never exceed the distance along the blade to
  // the circle of the last passage at its direction (the linear theory's (T - T_prev) . dir plus
  // the circles' second-order term): the grid's lines record surfaces only where a tip crossed
  // material, and a tip that grazed past a wall (a hole, an earlier pass) left none.
  struct Passage {
    Vec2 centre{};
    double angle = -std::numeric_limits<double>::infinity();
  };
  static constexpr int kPassageBins = 1024;
  static int passage_bin(Vec2 dir) noexcept {
    // Pseudo-angle in [0, 4): monotone in the direction's angle, one unit per quadrant.
    const double ax = std::abs(dir.x), ay = std::abs(dir.y);
    const double r = ax + ay > 0.0 ? ay / (ax + ay) : 0.0;
    const double q = dir.x >= 0.0 ? (dir.y >= 0.0 ? r : 4.0 - r) : (dir.y >= 0.0 ? 2.0 - r : 2.0 + r);
    const int b = static_cast<int>(q * (kPassageBins / 4));
    return b >= kPassageBins ? b - kPassageBins : b;
  }

  // Area of the material (m^2): the intervals' lengths times the spacing, the mean of the two
  // families (an edge along one family's lines is sampled by its lines but measured exactly by the
  // other's).
  double area() const noexcept;
  double area(int f) const noexcept;
  // overlap(): the longest piece of material of a family-0 line inside the disc (centre c,
  // radius r), m.

 private:
  // The chip of an edge at e (direction dir from the centre at tcp, coming from e0) as tooth `me`
  // sees it; ahead_as_before: the line ahead too as it was before this tooth's pass (the edge at
  // a time within the step, when this step's cuts were still ahead).
  double chip(Vec2 tcp, Vec2 e0, Vec2 e, Vec2 dir, Observer me, bool ahead_as_before) const noexcept;
  std::uint32_t remove_crossings(const StepContext& ctx, int family, Vec2 dir0, Vec2 dir1, double phi0,
                                 Observer me) noexcept;
  // One piece of the tip's path, between sa and sb (fractions of the step), on which its
  // across-coordinate is monotone; side: the sign of the direction's along component there.
  std::uint32_t remove_piece(const StepContext& ctx, int family, const edge::Piece& piece, Observer me) noexcept;
  // Removes what the tip's crossing of line k takes, the tool centre at t, the tip's direction
  // (along, across) = (cu, q) there, `side` the sign of cu, drift the centre's motion per radian;
  // whether material went.
  bool cut_at_crossing(int family, int k, Vec2 t, double q, double cu, double side, Vec2 drift,
                       Observer me) noexcept;
  std::uint32_t remove_crossings_wide(const StepContext& ctx, int family, double phi0, Observer me) noexcept;

  struct Box {
    double x0, x1, y0, y1;
  };
  static Box bounding_box(const Outline& outline) noexcept;
  int lines_over(double extent) const noexcept;
  // The initial material of the outline into count0_ / slot0_ (sized by setup), then reset(); false
  // with the first line that needs more than k_ intervals, or when the sizes differ.
  bool fill(const Outline& outline, int* bad_family, int* bad_line, std::size_t* bad_pieces) noexcept;

  static bool own_pass(const GridOwner& o, Observer who) noexcept {
    return o.tooth == who.tooth && who.angle - o.angle < std::numbers::pi;
  }
  void set_lo(Interval& s, const GridBound& b, Observer by) noexcept;
  void set_hi(Interval& s, const GridBound& b, Observer by) noexcept;

  Family family_[2];
  int k_ = 0;
  double r2_ = 0.0;
  double radius_ = 0.0, tolerance_ = 0.0, spacing_ = 0.0;
  std::vector<LineCrossing> cross_;  // scratch of fill(), reserved at set-up
  bool overflow_ = false;  // within one cut(): a split found no free slot
  std::vector<std::uint8_t> count_[2];
  std::vector<Interval> slot_[2];
  int teeth_ = 1;
  double min_piece_ = 0.0;  // m, kMinPieceOfSpacing * spacing
  std::vector<Crossing> crossing_[2];
  std::vector<Passage> passage_;         // kPassageBins, set up
  std::vector<std::uint8_t> count0_[2];  // the initial workpiece, for reset()
  std::vector<Interval> slot0_[2];
};

static_assert(Workpiece<DexelGrid>);

}  // namespace dexelmill
