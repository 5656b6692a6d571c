// The workpiece: parallel dexels along x (the feed direction), sorted by their lateral coordinate y,
// in arrays whose capacity is fixed at set-up (paper section 2.1).
//
// Dexel i is the segment from (x_start_i, y_i) to (x_end, y_i); material lies on it. Cutting moves
// the start point (r_b = c). Each dexel also records the cut that last shaped it: the lateral
// position of the tool centre then (NaN while the dexel still is the original face), the tooth and
// the spindle angle. With its start point the centre gives that cut's arc, from which the material
// boundary between dexels is reconstructed (docs/paper-notes.md item 4). The state before the last cut is
// kept too, so that a tooth measuring its chip sees the surface left by the teeth before it, not the
// one it is cutting itself.
#pragma once

#include <cstddef>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <vector>

#include "dexelmill/outline.hpp"
#include "dexelmill/state_io.hpp"

namespace dexelmill {

struct WorkpieceParams {
  double x_begin = 0.0;  // m, the face the tool enters through
  double x_end = 0.2;    // m
  double y_begin = -0.05;
  double y_end = 0.05;
  int initial_dexels = 200;     // spread evenly, at the centres of equal strips
  std::size_t capacity = 65536; // dexels, fixed at set-up
  // The material model. false: this file's field, one interval per dexel cut from the -x side
  // (the paper's model: straight cuts along x into the rectangle above). true: DexelGrid, two
  // families of lines with several intervals each, for any path and any outline.
  bool general = false;
  Outline outline;              // general only; empty: the rectangle [x_begin, x_end] x [y_begin, y_end]
  double spacing = 0.0;         // m between the grid's lines (general only)
  int intervals = 8;            // material intervals per line (general only)
  // 2.5D: the workpiece spans z_bottom .. z_top (m) and is held as a stack of layers (general
  // only), each with its own planar material; `layers` are their boundaries, ascending from
  // z_bottom to z_top. The tool's tip is at z_top - depth (Input::depth). Not layered: one layer
  // of the depth of cut that moves with the tool (the paper's model), cut into tool.slices slices.
  bool layered = false;
  double z_bottom = 0.0, z_top = 0.0;
  std::vector<double> layers;

  // The material's outline: the one given, or the rectangle x_begin .. y_end.
  Outline shape() const { return outline.empty() ? Outline::rectangle(x_begin, x_end, y_begin, y_end) : outline; }
  // Takes the outline, and its bounding box as the extent (x_begin .. y_end).
  void set_outline(const Outline& o) {
    outline = o;
    x_begin = x_end = o.outer.at(0).x;
    y_begin = y_end = o.outer.at(0).y;
    for (const Vec2& p : o.outer) {
      x_begin = std::min(x_begin, p.x);
      x_end = std::max(x_end, p.x);
      y_begin = std::min(y_begin, p.y);
      y_end = std::max(y_end, p.y);
    }
  }
};

struct DexelRange {
  std::size_t begin = 0;
  std::size_t end = 0;  // one past the last
};

// A surface record: a dexel's start point and the lateral tool-centre position of the cut that
// made it (NaN: the original flat face).
// drift: the tool centre's advance in x per radian of spindle turn during that cut (m/rad); the
// surface a tooth leaves is a trochoid, x = T_x(psi) + R cos(psi), not a circle, and the drift
// carries the arc's reconstruction from the circle to the trochoid to first order.
struct SurfacePoint {
  double x_start = 0.0;
  double centre_y = std::numeric_limits<double>::quiet_NaN();
  double drift = 0.0;
};

// Who is asking: tooth `tooth` at cumulative spindle angle `angle` (rad). Cuts that this tooth made
// less than half a revolution ago belong to its current pass and are looked through.
struct Observer {
  int tooth = -1;
  double angle = 0.0;
};

class DexelField {
 public:
  static constexpr double kUncut = std::numeric_limits<double>::quiet_NaN();

  // Allocates all memory. The parameters are checked by Model::validate; tool_radius is the
  // radius of the arcs the cuts leave.
  void setup(const WorkpieceParams& params, double tool_radius);
  // Back to the initial dexels, without allocating.
  void reset() noexcept;
  // The dexels into / from a state buffer (Simulator::save_state); the same set-up on both sides.
  void save(StateWriter& w) const noexcept {
    w.vector(y_);
    w.vector(record_);
    w.vector(owner_);
  }
  void load(StateReader& r) noexcept {
    r.vector(y_);
    r.vector(record_);
    r.vector(owner_);
  }
  std::size_t max_state_bytes() const noexcept {
    return 3 * sizeof(std::uint64_t) + capacity_ * (sizeof(double) + sizeof(Record) + sizeof(Owner));
  }
  // The dexels of another field of the same set-up (within the reserved capacity: no allocation).
  void copy_state_from(const DexelField& o) noexcept {
    y_ = o.y_;
    record_ = o.record_;
    owner_ = o.owner_;
  }

  std::size_t size() const noexcept { return y_.size(); }
  std::size_t capacity() const noexcept { return capacity_; }
  bool full() const noexcept { return y_.size() >= capacity_; }
  double y(std::size_t i) const noexcept { return y_[i]; }
  double x_start(std::size_t i) const noexcept { return record_[i].now.x_start; }
  double cut_centre_y(std::size_t i) const noexcept { return record_[i].now.centre_y; }
  double x_begin() const noexcept { return params_.x_begin; }
  double x_end() const noexcept { return params_.x_end; }
  double y_begin() const noexcept { return params_.y_begin; }
  double y_end() const noexcept { return params_.y_end; }
  bool empty(std::size_t i) const noexcept { return x_start(i) >= params_.x_end; }

  // Where a tool disc (centre c, radius r) stands against the material, from the dexels under it
  // (|y_i - c.y| < r) that still hold material [x_start_i, x_end]:
  //  - overlap: the longest piece of one dexel's material inside the disc (m);
  //  - ahead_by: the most the disc reaches past a dexel's start point, c.x + sqrt(r^2 - dy^2) -
  //    x_start_i (m). With one interval per dexel, material is cut from the -x side only, so a disc
  //    may enter material where it is ahead_by <= 0 (in front of every dexel it covers) and nowhere
  //    else; -infinity when no dexel with material lies under the disc.
  // O(dexels under the disc); for the checks of update(), not for the step.
  struct DiscContact {
    double overlap = 0.0;
    double ahead_by = -std::numeric_limits<double>::infinity();
  };
  DiscContact contact(double cx, double cy, double r) const noexcept;

  // Area of the material (m^2): the length from the reconstructed boundary (boundary_at, the arcs
  // the cuts left) to x_end, integrated over y by the midpoint rule with 16 points between
  // neighbouring dexels (and out to the workpiece's edges). Offline: O(16 dexels).
  double area() const noexcept;

  // Dexels with lo <= y <= hi (binary search).
  DexelRange range(double lo, double hi) const noexcept;
  // The same, searching outwards from `hint` (an index near lo), so that a query near the last one
  // costs O(1) instead of O(log N); the hint is updated to the range's begin.
  DexelRange range(double lo, double hi, std::size_t* hint) const noexcept;
  // The dexels an edge sweeps moving from y0 to y1: those with min(y0, y1) - tol <= y <=
  // max(y0, y1) + tol. On entry *hint is an index near lower_bound(y0); on return it is exactly
  // lower_bound(y1). The search walks only over the dexels of the result and those next to it.
  DexelRange sweep(double y0, double y1, double tol, std::size_t* hint) const noexcept;
  // First dexel with y_i >= y (resp. > y), searching from `hint`.
  std::size_t lower_bound(double y, std::size_t hint) const noexcept;
  std::size_t upper_bound(double y, std::size_t hint) const noexcept;
  // Index of the dexel nearest to y, or size() when there is none.
  std::size_t nearest(double y) const noexcept;

  // Material removal by `by`: the dexel now starts at x (clipped to its end), cut with the tool
  // centre at lateral position centre_y. `offset` = sqrt(R^2 - (y_i - centre_y)^2) when the caller
  // already has it; the first form computes it.
  void cut(std::size_t i, double x, double centre_y, double drift, Observer by) noexcept;
  void cut(std::size_t i, double x, double centre_y, double drift, double offset,
           Observer by) noexcept;

  // Inserts a dexel keeping the order, made by `by` from the surface `before` (which it records as
  // its state before the cut); refused (false) when the field is full. Does not look for near
  // neighbours: the caller decides that with `nearest`.
  bool insert(double y, SurfacePoint now, SurfacePoint before, Observer by) noexcept;

  // Estimated start of material at lateral position y as `who` sees it, reconstructed from the
  // arcs recorded by the two dexels around y (the larger of the two: every recorded arc bounds a
  // region the tool disc has swept). x = +infinity where there is no material (outside the
  // workpiece in y).
  SurfacePoint boundary_at(double y, Observer who) const noexcept;
  // The same with a search hint (updated to lower_bound(y)).
  SurfacePoint boundary_at(double y, Observer who, std::size_t* hint) const noexcept;
  // The same when k = lower_bound(y) is known.
  SurfacePoint boundary_from(std::size_t k, double y, Observer who) const noexcept;

  std::size_t bytes() const noexcept { return capacity_ * bytes_per_dexel(); }
  static constexpr std::size_t bytes_per_dexel() noexcept {
    return sizeof(double) + sizeof(Record) + sizeof(Owner);
  }

 private:
  // One recorded surface, as recorded and in the form the reconstruction evaluates:
  //   x(y) = base + gain sqrt(max(R^2 - (y - pivot)^2, 0)) + slope (y - pivot),
  // valid where (y - pivot)^2 <= reach2. For the arc of a cut this is the front branch
  // x = T_x + R cos(psi) carried to the trochoid by the drift (psi - psi_i ~ its sine):
  //   x = x_i + (c - c_i) + drift (dy c_i - c dy_i) / R^2,  c = sqrt(R^2 - dy^2), dy = y - centre,
  // so base = x_i - c_i, gain = 1 - drift dy_i / R^2, slope = drift c_i / R^2. The flat face and
  // an empty dexel are constants valid everywhere (gain = slope = 0, reach2 = infinity).
  // One cache line each (alignas: the vector then allocates with 64-byte alignment). Unaligned,
  // as malloc happens to place them, every surface straddles two lines and a step is up to 40 %
  // slower, depending on what the heap did before.
  struct alignas(64) Surface {
    double x_start = 0.0;
    double centre_y = kUncut;
    double drift = 0.0;
    double base = 0.0, gain = 0.0, slope = 0.0, pivot = 0.0;
    double reach2 = std::numeric_limits<double>::infinity();
  };
  struct Record {
    Surface now;     // the dexel's surface
    Surface before;  // the surface before the last cut, seen by the tooth that made that cut
  };
  static_assert(sizeof(Surface) == 64, "one cache line");
  struct Owner {     // who made the last cut
    double angle = -1e300;
    std::int32_t tooth = -1;
  };

  Surface make_surface(double y, double x, double centre_y, double drift, double offset) const noexcept;
  double arc_offset(double y, double centre_y) const noexcept;
  // Whether the last cut of a dexel belongs to `who`'s current pass (its own tooth, less than
  // half a turn ago): then `who` sees the surface from before it.
  static bool own_pass(const Owner& o, Observer who) noexcept {
    return o.tooth == who.tooth && who.angle - o.angle < kHalfTurn;
  }
  const Surface& seen_by(std::size_t i, Observer who) const noexcept {
    return own_pass(owner_[i], who) ? record_[i].before : record_[i].now;
  }
  // The value of a recorded surface at y, and whether the surface reaches y.
  double value(const Surface& s, double y, bool* valid) const noexcept {
    const double dy = y - s.pivot;
    const double t = dy * dy;
    const double d2 = r2_ - t;
    *valid = t <= s.reach2;
    return s.base + s.gain * std::sqrt(d2 > 0.0 ? d2 : 0.0) + s.slope * dy;
  }
  // First index i with y(i) >= y (upper: > y), walking from k, with a binary search when the
  // walk does not end within a few dexels.
  template <bool kUpper>
  std::size_t bound(double y, std::size_t k) const noexcept;
  static constexpr double kHalfTurn = std::numbers::pi;

  WorkpieceParams params_;
  double r2_ = 0.0;
  double inv_r2_ = 0.0;
  std::size_t capacity_ = 0;
  std::vector<double> y_;
  std::vector<Record> record_;
  std::vector<Owner> owner_;
  // lower_bound(y) by binary search over all dexels.
  std::size_t search(double y) const noexcept {
    return static_cast<std::size_t>(std::lower_bound(y_.begin(), y_.end(), y) - y_.begin());
  }
};

// Hot paths, inline: they run for every tooth in every step.


template <bool kUpper>
inline std::size_t DexelField::bound(double y, std::size_t k) const noexcept {
  const std::size_t n = y_.size();
  const double* v = y_.data();
  // Dexel values before the bound: y(i) < y (lower) or y(i) <= y (upper).
  const auto before = [y](double vi) { return kUpper ? vi <= y : vi < y; };
  if (k > n) k = n;
  for (int walk = 0; walk < 8; ++walk) {  // an edge moves little between steps
    if (k > 0 && !before(v[k - 1])) {
      --k;
    } else if (k < n && before(v[k])) {
      ++k;
    } else {
      return k;
    }
  }
  return static_cast<std::size_t>(std::partition_point(v, v + n, before) - v);
}

inline std::size_t DexelField::lower_bound(double y, std::size_t hint) const noexcept {
  return bound<false>(y, hint);
}

inline DexelRange DexelField::sweep(double y0, double y1, double tol, std::size_t* hint) const noexcept {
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

inline SurfacePoint DexelField::boundary_from(std::size_t k, double y, Observer who) const noexcept {
  constexpr double kNone = std::numeric_limits<double>::infinity();
  const std::size_t n = y_.size();
  if (y < params_.y_begin || y > params_.y_end || n == 0) return {kNone, kUncut};
  if (k > 0 && k < n) {
    // Between two dexels, the usual case: both arcs, combined without data-dependent branches
    // (they would be mispredicted from tooth to tooth).
    const Surface& a = seen_by(k - 1, who);
    const Surface& b = seen_by(k, who);
    bool va = false, vb = false;
    const double xa = value(a, y, &va);
    const double xb = value(b, y, &vb);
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
  const double x = value(s, y, &valid);
  return {valid ? x : s.x_start, s.centre_y, s.drift};
}

inline DexelField::Surface DexelField::make_surface(double y, double x, double centre_y, double drift,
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
  s.gain = 1.0 - drift * dyi * inv_r2_;
  s.slope = drift * offset * inv_r2_;
  s.pivot = centre_y;
  s.reach2 = r2_;
  return s;
}

inline void DexelField::cut(std::size_t i, double x, double centre_y, double drift, double offset,
                     Observer by) noexcept {
  Record& r = record_[i];
  Owner& o = owner_[i];
  if (!own_pass(o, by)) r.before = r.now;  // a second cut in the same pass keeps `before`
  r.now = make_surface(y_[i], x, centre_y, drift, offset);
  o.tooth = by.tooth;
  o.angle = by.angle;
}

}  // namespace dexelmill
