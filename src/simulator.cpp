#include "dexelmill/simulator.hpp"

#include <algorithm>
#include <cmath>
#include <tuple>
#include <type_traits>

#include "dexelmill/force_law.hpp"
#include "dexelmill/geometry.hpp"
#include "fast_math.hpp"

namespace dexelmill {

namespace {
constexpr double kTwoPi = 2.0 * kPi;
}  // namespace

Model Simulator::frame_of(const Model& model) {
  Model m = model;
  if (model.clockwise) {
    // Mirrored at y = 0: a clockwise tooth at angle a is a counter-clockwise one at -a, the teeth
    // follow each other in the same order and pitches; the workpiece's y extent flips.
    m.tool.start_angle = -model.tool.start_angle;
    m.workpiece.y_begin = -model.workpiece.y_end;
    m.workpiece.y_end = -model.workpiece.y_begin;
    m.workpiece.outline = model.workpiece.outline.mirrored_y();
    m.tool.runout_angle = -model.tool.runout_angle;
  }
  return m;
}

Simulator::Simulator(const Model& model) : model_(model), frame_(frame_of(model)) {
  model_.validate();
  structure_.setup(frame_.structure, frame_.cycle_time(), frame_.steps_per_cycle_limit());
  tool_ = Tool::compile(frame_.tool);
  general_ = frame_.workpiece.general;
  layered_ = frame_.workpiece.layered;
  linear_law_ = frame_.cutting.linear();
  resolve_contact_ = frame_.resolve_contact && frame_.structure.kind != StructureKind::rigid &&
                     frame_.structure.integrator == Integrator::exact;
  plain_ = linear_law_ && !layered_ && frame_.tool.slices == 1 && frame_.tool.helix == 0.0 && !tool_.runout &&
           frame_.cutting.ka == 0.0;
  const WorkpieceParams& w = frame_.workpiece;
  const int n = layered_ ? static_cast<int>(w.layers.size()) - 1 : frame_.tool.slices;
  slices_.resize(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) {
    Slice& sl = slices_[static_cast<std::size_t>(k)];
    if (general_) {
      WorkpieceParams box = w;  // the single field only answers questions on the box
      box.initial_dexels = 1;
      box.capacity = 1;
      sl.field.setup(box, frame_.tool.radius);
      if (k == 0) {
        sl.grid.setup(w.shape(), w.spacing, w.intervals, frame_.tool.radius, frame_.tool.teeth);
      } else {
        sl.grid = slices_[0].grid;  // the same initial material, copied (set-up only)
      }
    } else {
      sl.field.setup(w, frame_.tool.radius);
    }
    if (layered_) {
      sl.z_lo = w.layers[static_cast<std::size_t>(k)];
      sl.z_hi = w.layers[static_cast<std::size_t>(k) + 1];
    }
  }
  s_ = &slices_[0];
  // What a saved state must match: every parameter of its model, the layout (its size, the slices
  // and teeth, the material model) and the state's version.
  fingerprint_ = 0x44584d53u;  // "DXMS"
  for (const std::uint64_t v : {model_hash(model_), static_cast<std::uint64_t>(state_capacity()),
                                static_cast<std::uint64_t>(n), static_cast<std::uint64_t>(tool_.teeth),
                                static_cast<std::uint64_t>(general_), static_cast<std::uint64_t>(layered_),
                                static_cast<std::uint64_t>(kStateVersion)}) {
    fingerprint_ = (fingerprint_ ^ v) * 0x100000001b3ull;  // FNV-1a style mixing
  }
  reset();
}

// The state's plain values, listed once: saved, loaded, copied and counted from these lists (the
// slices' materials and the structure have their own save/load/copy).
constexpr auto Simulator::slice_values() noexcept {
  return std::make_tuple(&Slice::edge_prev, &Slice::dir_prev, &Slice::hint, &Slice::chip, &Slice::lag, &Slice::width);
}

constexpr auto Simulator::state_values() noexcept {
  return std::make_tuple(&Simulator::placed_, &Simulator::spindle_, &Simulator::u_prev_, &Simulator::tcp_prev_,
                         &Simulator::chip_, &Simulator::steps_, &Simulator::cycles_, &Simulator::step_flags_,
                         &Simulator::halted_, &Simulator::depth_prev_, &Simulator::cut_any_, &Simulator::held_);
}

std::size_t Simulator::state_capacity() const noexcept {
  std::size_t n = sizeof(fingerprint_) + Structure::max_state_bytes();
  std::apply([&](auto... m) { n += (sizeof(this->*m) + ...); }, state_values());
  for (const Slice& sl : slices_) {
    n += sl.field.max_state_bytes() + sl.grid.max_state_bytes();
    std::apply([&](auto... m) { n += (sizeof(sl.*m) + ...); }, slice_values());
  }
  return n;
}

// Saving and loading walk the same lists (Io: StateWriter or StateReader).
template <class Io, class Self>
void Simulator::state_io(Io& io, Self& sim) noexcept {
  for (auto& sl : sim.slices_) {
    if constexpr (std::is_same_v<Io, StateWriter>) {
      sl.field.save(io);
      sl.grid.save(io);
    } else {
      sl.field.load(io);
      sl.grid.load(io);
    }
    std::apply([&](auto... m) { (io.value(sl.*m), ...); }, slice_values());
  }
  if constexpr (std::is_same_v<Io, StateWriter>) {
    sim.structure_.save(io);
  } else {
    sim.structure_.load(io);
  }
  std::apply([&](auto... m) { (io.value(sim.*m), ...); }, state_values());
}

std::size_t Simulator::save_state(void* buffer, std::size_t size) const noexcept {
  StateWriter w(buffer, size);
  w.value(fingerprint_);
  state_io(w, *this);
  return w.ok() ? w.size() : 0;
}

Result Simulator::load_state(const void* buffer, std::size_t size) noexcept {
  StateReader r(buffer, size);
  std::uint64_t fingerprint = 0;
  r.value(fingerprint);
  if (!r.ok() || fingerprint != fingerprint_) return Result::invalid_input;  // nothing changed
  state_io(r, *this);
  if (!r.ok() || r.size() != size) {
    reset();
    return Result::invalid_input;
  }
  return Result::ok;
}

Result Simulator::copy_state_from(const Simulator& o) noexcept {
  if (o.fingerprint_ != fingerprint_) return Result::invalid_input;
  for (std::size_t k = 0; k < slices_.size(); ++k) {
    Slice& a = slices_[k];
    const Slice& b = o.slices_[k];
    a.field.copy_state_from(b.field);
    a.grid.copy_state_from(b.grid);
    std::apply([&](auto... m) { ((a.*m = b.*m), ...); }, slice_values());
  }
  structure_.copy_state_from(o.structure_);
  std::apply([&](auto... m) { ((this->*m = o.*m), ...); }, state_values());
  return Result::ok;
}

void Simulator::reset() noexcept {
  for (Slice& sl : slices_) {
    sl.field.reset();
    sl.grid.reset();
    sl.chip.fill(0.0);
    sl.width = 0.0;
    sl.lag = 0.0;
  }
  placed_ = false;
  spindle_.reset();
  steps_ = 0;
  cycles_ = 0;
  chip_.fill(0.0);
  held_ = {};
  halted_ = 0;
  depth_prev_ = 0.0;
  cut_any_ = false;
}

std::size_t Simulator::state_bytes() const noexcept {
  std::size_t bytes = sizeof(*this) + slices_.size() * sizeof(Slice);
  for (const Slice& sl : slices_) bytes += sl.field.bytes() + sl.grid.bytes();
  return bytes;
}

double Simulator::volume() const noexcept {
  double v = 0.0;
  for (const Slice& sl : slices_) v += sl.grid.area() * (sl.z_hi - sl.z_lo);
  return v;
}

void Simulator::slice_geometry(int k, double depth, double* width, double* lag) const noexcept {
  if (layered_) {
    const Slice& sl = slices_[static_cast<std::size_t>(k)];
    const double tip = frame_.workpiece.z_top - depth;
    const double lo = std::max(sl.z_lo, tip);
    *width = std::max(0.0, sl.z_hi - lo);
    // The middle of the part in cut (or of the layer, not in cut) above the tip.
    const double mid = *width > 0.0 ? 0.5 * (lo + sl.z_hi) : 0.5 * (sl.z_lo + sl.z_hi);
    *lag = std::max(0.0, mid - tip) * tool_.tan_helix_over_radius;
    return;
  }
  const double w = depth / static_cast<double>(slices_.size());
  *width = w;
  *lag = (k + 0.5) * w * tool_.tan_helix_over_radius;
}

void Simulator::place(Vec2 u, double depth) noexcept {
  structure_.reset(u);
  const Vec2 tcp = structure_.position(u);
  tcp_prev_ = tcp;
  u_prev_ = u;
  for (int k = 0; k < slices(); ++k) {
    Slice& sl = slices_[static_cast<std::size_t>(k)];
    double width = 0.0, lag = 0.0;
    slice_geometry(k, depth, &width, &lag);
    const double c = std::cos(lag), sn = -std::sin(lag);  // turned back by the lag
    for (int j = 0; j < tool_.teeth; ++j) {
      sl.dir_prev[j] = tool_.direction(j, c, sn);
      const Vec2 o = tool_.runout ? tool_.offset(j, sl.dir_prev[j], 1.0, 0.0) : Vec2{};
      sl.edge_prev[j] = tcp + o + tool_.radius * sl.dir_prev[j];
      sl.hint[j] = 0;
    }
    sl.chip.fill(0.0);
    sl.lag = lag;
    sl.width = 0.0;  // layered: enter_layers() checks where the tip starts
  }
  chip_.fill(0.0);
  placed_ = true;
}

Result Simulator::update(const Input& in, Output& out) noexcept {
  const bool valid = std::isfinite(in.u_x) && std::isfinite(in.u_y) &&
                     std::abs(in.u_x) <= kMaxInputCoordinate && std::abs(in.u_y) <= kMaxInputCoordinate &&
                     in.spindle_rpm >= 0.0 && in.spindle_rpm <= kMaxInputRpm && in.depth >= 0.0 &&
                     in.depth <= kMaxInputDepth;  // comparisons are false for NaN
  if (!valid) {  // the last output again, rebuilt from the unchanged state
    write_output(out);
    out.flags |= flag::invalid_input;
    return Result::invalid_input;
  }
  const Vec2 u{in.u_x, mirror_y() * in.u_y};  // into the simulator's frame
  step_flags_ = 0;
  Vec2 force_sum{};
  double torque_sum = 0.0, fz_sum = 0.0;
  StepForce last{};
  int n = 0;
  if (!placed_) {
    place(u, in.depth);
    if (halted_ == 0) halted_ |= check_motion(u, in.depth, true);
    if (layered_ && halted_ == 0) halted_ |= enter_layers(u, in.depth);  // placed at a depth
  } else {
    if (halted_ == 0) halted_ |= check_motion(u, in.depth, depth_prev_ <= 0.0);
    // Layers of a 2.5D workpiece: a depth that rises brings the tip into the layers below.
    if (layered_ && halted_ == 0) halted_ |= enter_layers(u, in.depth);
    // One planar layer: a depth of cut that steps up over the workpiece would put the new, deeper
    // layer under material the model already counts as cut. A ramp (LinuxCNC's depth_ramp.ngc
    // rises by 1 um per 1 ms cycle) stays far below 1 % of the depth per cycle.
    // The general workpiece has its one layer only once something is cut: before that the tool
    // may go down anywhere its disc meets no material (a pre-drilled hole, beside the block).
    if (!layered_ && halted_ == 0 && depth_prev_ > 0.0 && in.depth > 1.01 * depth_prev_ + model_.tolerance &&
        over_workpiece(u)) {
      const bool down_in_air = general_ && !cut_any_ && grid().overlap(tcp_prev_, tool_.radius) <=
                                                            kEntryMarginOfRadius * tool_.radius + model_.tolerance;
      if (!down_in_air) halted_ |= flag::path_not_representable;
    }
    const double omega = in.spindle_rpm * kTwoPi / 60.0;
    const double cycle = model_.cycle_time();
    // The general workpiece's removal holds up to kMaxFeedPerToothOfRadius: the commanded advance
    // over the smallest pitch (a whole turn for one tooth).
    if (halted_ == 0 && general_ && in.depth > 0.0 && omega > 0.0 && over_workpiece(u) &&
        norm(u - u_prev_) * tool_.min_pitch / (omega * cycle) >
            (1.0 + 1e-6) * kMaxFeedPerToothOfRadius * tool_.radius) {
      halted_ |= flag::feed_per_tooth_too_large;
    }
    // Halted: the tool follows the command, but nothing is cut.
    const double depth = halted_ != 0 ? 0.0 : in.depth;
    n = model_.substeps;
    if (model_.max_angle_per_step > 0.0) {
      const double wanted = std::ceil(omega * cycle / model_.max_angle_per_step);
      if (wanted > model_.max_substeps) {
        n = model_.max_substeps;
        step_flags_ |= flag::substeps_limited;
      } else if (wanted > n) {
        n = static_cast<int>(wanted);
      }
    }
    const double h = cycle / n;
    for (int k = 1; k <= n; ++k) {
      const double w = static_cast<double>(k) / n;
      const Vec2 uk = (k == n) ? u : u_prev_ + w * (u - u_prev_);
      last = step(uk, omega, depth, h, n);
      cut_any_ = cut_any_ || last.cutting_dexels > 0;
      force_sum = force_sum + last.force;
      torque_sum += last.torque;
      fz_sum += last.fz;
      if (step_log_ != nullptr && static_cast<std::size_t>(k - 1) < step_log_capacity_) {
        step_log_[k - 1] = {(static_cast<double>(cycles_) + w) * cycle, last.force.x,
                            mirror_y() * last.force.y, last.torque, spindle_.angle()};
      }
    }
    force_sum = (1.0 / n) * force_sum;
    torque_sum /= n;
    fz_sum /= n;
    u_prev_ = u;
    ++cycles_;
    if (halted_ == 0 && omega == 0.0) halted_ |= check_standing(in.depth);
    halted_ |= step_flags_ & flag::intervals_exhausted;
  }
  depth_prev_ = in.depth;

  step_flags_ |= halted_;
  held_ = {last, force_sum, torque_sum, fz_sum, step_flags_, static_cast<std::uint32_t>(n)};
  write_output(out);
  if (halted_ != 0) return Result::halted;
  return (step_flags_ & flag::capacity_reached) ? Result::capacity_reached : Result::ok;
}

std::uint32_t Simulator::check_motion(Vec2 u, double depth, bool entering) const noexcept {
  if (!(depth > 0.0)) return 0;  // nothing is cut without a depth of cut
  const double r = tool_.radius;
  const double tol = model_.tolerance;
  const Vec2 a = u_prev_;  // place() has set it on the first cycle
  if (!over_workpiece(u)) return 0;
  if (general()) {
    // Layered: each layer's entry is checked by enter_layers().
    if (layered_) return 0;
    // Any planar motion; the cut must start beside the material, not in it (a plunge is not a
    // planar cut).
    if (entering && grid().overlap(tcp_prev_, r) > kEntryMarginOfRadius * r + tol) {
      return flag::path_not_representable;
    }
    return 0;
  }
  const Vec2 du = u - a;
  // Along x only: forwards into the material ahead, or back along the slot already cut.
  if (std::abs(du.y) > tol) return flag::path_not_representable;
  if (entering) {
    // The cut starts here (first cycle, or the depth rose from zero): the disc must stand in
    // front of the material it covers, not in it or past it.
    const DexelField::DiscContact k = field().contact(tcp_prev_.x, tcp_prev_.y, r);
    if (k.ahead_by > kEntryMarginOfRadius * r + tol) return flag::path_not_representable;
  }
  return 0;
}

std::uint32_t Simulator::placement_conflict(double depth) const noexcept {
  if (!placed_ || !(depth > 0.0) || !over_workpiece(u_prev_)) return 0;
  // The rule a cut's first cycle applies (check_motion, enter_layers): the disc, at the depth,
  // may reach into material by at most kEntryMarginOfRadius of its radius.
  const double r = tool_.radius;
  double reach = 0.0;
  for (int k = 0; k < slices(); ++k) {
    double width = 0.0, lag = 0.0;
    slice_geometry(k, depth, &width, &lag);
    if (width <= 0.0) continue;
    reach = std::max(reach, general() ? grid(k).overlap(tcp_prev_, r)
                                      : field(k).contact(tcp_prev_.x, tcp_prev_.y, r).ahead_by);
  }
  return reach > kEntryMarginOfRadius * r + model_.tolerance ? flag::path_not_representable : 0;
}

bool Simulator::over_workpiece(Vec2 u) const noexcept {
  // The disc swept from u_prev_ to u meets the workpiece's extent.
  const double r = tool_.radius;
  const Vec2 a = u_prev_;
  const DexelField& box = field();
  return std::max(a.x, u.x) + r > box.x_begin() && std::min(a.x, u.x) - r < box.x_end() &&
         std::max(a.y, u.y) + r > box.y_begin() && std::min(a.y, u.y) - r < box.y_end();
}

std::uint32_t Simulator::enter_layers(Vec2 u, double depth) noexcept {
  const double r = tool_.radius;
  const double tol = model_.tolerance;
  // The steepest ramp whose end face the model clears without a force (rise over run per cycle).
  const double descent = depth - depth_prev_;
  const double run = norm(u - u_prev_);
  for (int k = 0; k < slices(); ++k) {
    Slice& sl = slices_[static_cast<std::size_t>(k)];
    double width = 0.0, lag = 0.0;
    slice_geometry(k, depth, &width, &lag);
    const bool entering = width > 0.0 && sl.width <= 0.0;
    sl.width = width;
    if (!entering || !over_workpiece(u)) continue;
    if (sl.grid.overlap(tcp_prev_, r) <= kEntryMarginOfRadius * r + tol) continue;  // in air
    if (descent > kMaxRampSlope * run + tol) return flag::path_not_representable;  // a plunge
    bool overflow = false;
    sl.grid.clear_disc(tcp_prev_, r, Observer{-1, spindle_.total()}, &overflow);
    if (overflow) return flag::intervals_exhausted;
  }
  return 0;
}

std::uint32_t Simulator::check_standing(double depth) const noexcept {
  if (!(depth > 0.0)) return 0;
  double overlap = 0.0;
  for (int k = 0; k < slices(); ++k) {
    double width = 0.0, lag = 0.0;
    slice_geometry(k, depth, &width, &lag);
    if (width <= 0.0) continue;
    overlap = std::max(overlap, general() ? grid(k).overlap(tcp_prev_, tool_.radius)
                                          : field(k).contact(tcp_prev_.x, tcp_prev_.y, tool_.radius).overlap);
  }
  return overlap > model_.tolerance ? flag::spindle_stopped_in_material : 0;
}

// Everything in an Output is the state after the last valid cycle, so a refused input can be
// answered with the same output without keeping a copy of it.
void Simulator::write_output(Output& out) const noexcept {
  if (!placed_) {  // nothing accepted since reset
    out = Output{};
    out.dexels = dexel_count();
    return;
  }
  // Back from the simulator's frame (mirrored for a clockwise spindle).
  const double m = mirror_y();
  out.t = static_cast<double>(cycles_) * model_.cycle_time();
  out.u_x = u_prev_.x;
  out.u_y = m * u_prev_.y;
  out.x = tcp_prev_.x;
  out.y = m * tcp_prev_.y;
  const Vec2 v = structure_.velocity();
  out.vx = v.x;
  out.vy = m * v.y;
  out.fx = held_.last.force.x;
  out.fy = m * held_.last.force.y;
  out.torque = held_.last.torque;
  out.fz = held_.last.fz;
  out.fx_mean = held_.force_mean.x;
  out.fy_mean = m * held_.force_mean.y;
  out.torque_mean = held_.torque_mean;
  out.spindle_angle = spindle_.angle();
  out.chip = chip_;
  double chip_max = 0.0;
  for (int j = 0; j < tool_.teeth; ++j) chip_max = std::max(chip_max, chip_[j]);
  out.chip_max = chip_max;
  out.dexels = dexel_count();
  out.cutting_dexels = held_.last.cutting_dexels;
  out.flags = held_.flags;
  out.steps = steps_;
  out.steps_in_cycle = held_.steps_in_cycle;
}

Simulator::StepForce Simulator::step(Vec2 u, double omega, double depth, double h,
                                     int steps_in_cycle) noexcept {
  return plain_ ? step_pipeline<false>(u, omega, depth, h, steps_in_cycle)
                : step_pipeline<true>(u, omega, depth, h, steps_in_cycle);
}

// kTool: the tool of a real end mill (slices, helix, runout, layers, Kienzle's law); false is the
// paper's straight-fluted disc, one layer and the linear law, compiled without any of it.
template <bool kTool>
Simulator::StepForce Simulator::step_pipeline(Vec2 u, double omega, double depth, double h,
                                              int steps_in_cycle) noexcept {
  // Kinematics: spindle angle and tool-centre position at the end of the step.
  const double dphi = omega * h;
  if (tool_.teeth > 1 && dphi > tool_.min_pitch) step_flags_ |= flag::step_exceeds_pitch;
  const double theta0 = spindle_.angle();
  spindle_.turn(dphi);
  const double c1 = spindle_.cos();
  const double s1 = spindle_.sin();
  const Vec2 tcp1 = structure_.position(u);

  // Cutting and forces, tooth by tooth. What all teeth share is computed once.
  StepForce sf;
  const double radius = tool_.radius;
  StepContext ctx;
  ctx.tcp0 = tcp_prev_;
  ctx.tcp1 = tcp1;
  ctx.dT = tcp1 - tcp_prev_;
  ctx.dphi = dphi;
  ctx.inv_dphi = dphi > kMinArcAngle ? 1.0 / dphi : 0.0;
  ctx.drift = ctx.dT.x * ctx.inv_dphi;
  ctx.arc = model_.scheme == Scheme::arc && dphi > kMinArcAngle;
  ctx.short_asin = dphi <= kShortAsinAngle;
  // With no depth of cut (the tool above the workpiece) the edges move but nothing is removed;
  // a standing spindle removes nothing either (update() flags it when the tool is in material).
  // After an interval overflow (flag::intervals_exhausted) the material is no longer right: the
  // rest of the cycle cuts nothing, and update() halts.
  const bool cutting = depth > 0.0 && dphi > 0.0 && (step_flags_ & flag::intervals_exhausted) == 0;
  if constexpr (!kTool) {
    Slice& sl = slices_[0];
    s_ = &sl;
    for (int j = 0; j < tool_.teeth; ++j) {
      const Vec2 dir1 = tool_.direction(j, c1, s1);
      const Vec2 e1 = tcp1 + radius * dir1;
      double chip = 0.0;
      if (cutting) {
        chip = general_ ? cut_tooth_grid(ctx, j, sl.edge_prev[j], e1, sl.dir_prev[j], dir1, theta0 + tool_.angle[j],
                                         &sf.cutting_dexels)
                        : cut_tooth(ctx, j, sl.edge_prev[j], e1, sl.dir_prev[j], dir1, theta0 + tool_.angle[j],
                                    &sf.cutting_dexels);
      }
      const ToothForce f = tooth_force(model_.cutting, depth, chip);  // Eq. (7)
      const Vec2 fxy = to_xy(dir1, f);                                // Eq. (8)
      if (resolve_contact_ && cutting && (chip > 0.0) != (sl.chip[j] > 0.0)) {
        const Vec2 f_contact =
            chip > 0.0 ? fxy : -1.0 * to_xy(sl.dir_prev[j], tooth_force(model_.cutting, depth, sl.chip[j]));
        resolve_contact(ctx, j, sl.dir_prev[j], chip > 0.0, std::max(chip, sl.chip[j]), f_contact, h, &sf.jump);
      }
      sl.chip[j] = chip;
      chip_[j] = chip;
      sl.edge_prev[j] = e1;
      sl.dir_prev[j] = dir1;
      sf.force = sf.force + fxy;
      sf.torque += radius * f.tangential;  // Eq. (9)
    }
  } else {
    const ForceLaw& law = model_.cutting;
    double c0 = 1.0, s0 = 0.0;  // the spindle angle at the step's start, for runout
    if (tool_.runout) {
      c0 = std::cos(theta0);
      s0 = std::sin(theta0);
    }
    for (int j = 0; j < tool_.teeth; ++j) chip_[j] = 0.0;
    for (int k = 0, nk = slices(); k < nk; ++k) {
      Slice& sl = slices_[static_cast<std::size_t>(k)];
      s_ = &sl;
      double width = 0.0, lag = 0.0;
      slice_geometry(k, depth, &width, &lag);
      // The slice's teeth lag the tip's by `lag`: its spindle angle is theta - lag. Where the lag
      // changed since the last step (the depth moved), its teeth turned by that much less.
      double cs = c1, sn = s1;
      if (lag != 0.0) {
        const double cl = std::cos(lag), sl_ = std::sin(lag);
        cs = c1 * cl + s1 * sl_;
        sn = s1 * cl - c1 * sl_;
      }
      StepContext lctx = ctx;
      bool slice_cuts = cutting && width > 0.0;
      if (lag != sl.lag) {
        lctx.dphi = dphi - (lag - sl.lag);
        slice_cuts = slice_cuts && lctx.dphi > 0.0;
        lctx.inv_dphi = lctx.dphi > kMinArcAngle ? 1.0 / lctx.dphi : 0.0;
        lctx.drift = lctx.dT.x * lctx.inv_dphi;
        lctx.arc = model_.scheme == Scheme::arc && lctx.dphi > kMinArcAngle;
        lctx.short_asin = lctx.dphi <= kShortAsinAngle;
        sl.lag = lag;
      }
      for (int j = 0; j < tool_.teeth; ++j) {
        const Vec2 dir1 = tool_.direction(j, cs, sn);
        Vec2 e1 = tcp1 + radius * dir1;
        // Runout: each tooth turns about its own centre (Tool::offset): the tooth's centre moves
        // from where it was at the step's start to where it is now. The eccentric part turns with
        // the spindle itself, not with the slice.
        StepContext tctx = lctx;
        if (tool_.runout) {
          const Vec2 o1 = tool_.offset(j, dir1, c1, s1);
          e1 = e1 + o1;
          tctx.tcp0 = ctx.tcp0 + tool_.offset(j, sl.dir_prev[j], c0, s0);
          tctx.tcp1 = ctx.tcp1 + o1;
          tctx.dT = tctx.tcp1 - tctx.tcp0;
          tctx.drift = tctx.dT.x * tctx.inv_dphi;
        }
        double chip = 0.0;
        if (slice_cuts) {
          const double phi0 = theta0 - lag + tool_.angle[j];
          chip = general_ ? cut_tooth_grid(tctx, j, sl.edge_prev[j], e1, sl.dir_prev[j], dir1, phi0, &sf.cutting_dexels)
                          : cut_tooth_wide(tctx, j, sl.edge_prev[j], e1, sl.dir_prev[j], dir1, phi0, &sf.cutting_dexels);
        }
        // Eq. (7), or Kienzle's law
        const auto force_of = [&](double c) {
          return linear_law_ ? tooth_force(law, width, c) : tooth_force_kienzle(law, width, c);
        };
        const ToothForce f = force_of(chip);
        const Vec2 fxy = to_xy(dir1, f);  // Eq. (8)
        if (resolve_contact_ && slice_cuts && (chip > 0.0) != (sl.chip[j] > 0.0)) {
          const Vec2 f_contact = chip > 0.0 ? fxy : -1.0 * to_xy(sl.dir_prev[j], force_of(sl.chip[j]));
          resolve_contact(tctx, j, sl.dir_prev[j], chip > 0.0, std::max(chip, sl.chip[j]), f_contact, h, &sf.jump);
        }
        sl.chip[j] = chip;
        chip_[j] = std::max(chip_[j], chip);
        sl.edge_prev[j] = e1;
        sl.dir_prev[j] = dir1;
        sf.force = sf.force + fxy;
        sf.torque += radius * f.tangential;  // Eq. (9)
        sf.fz += law.ka * width * chip;
      }
    }
  }
  tcp_prev_ = tcp1;

  // Structure: the force moves the tool for the next step.
  structure_.advance(u, sf.force, steps_in_cycle, sf.jump);

  ++steps_;
  return sf;
}

void Simulator::resolve_contact(const StepContext& ctx, int j, Vec2 dir0, bool entering, double chip, Vec2 f,
                                double h, Vec2* jump) noexcept {
  // docs/paper-notes.md item 16. The edge on its arc at the fraction s of the step: the centre
  // moves along the step's chord, the direction turns by s dphi from dir0; the chip there as the
  // tooth saw the material before its pass. Bisection keeps `in` on the side of the material and
  // `out` on the other.
  const Observer me{j, spindle_.total()};
  const Vec2 e0 = ctx.tcp0 + tool_.radius * dir0;
  const auto chip_at = [&](double s) {
    const double a = s * ctx.dphi;
    const double ca = std::cos(a), sa = std::sin(a);
    const Vec2 dir{dir0.x * ca - dir0.y * sa, dir0.x * sa + dir0.y * ca};
    const Vec2 tcp = ctx.tcp0 + s * ctx.dT;
    return chip_before(tcp, e0, tcp + tool_.radius * dir, dir, me);
  };
  double in = entering ? 1.0 : 0.0, out = entering ? 0.0 : 1.0;
  // Where the material seen before the pass does not show the change between the step's ends
  // (the general workpiece's lines near a grazing tip), the step's end stays the contact's time.
  if (chip_at(out) > 0.0) return;
  double chip_in = chip;
  for (int it = 0; it < 12; ++it) {  // 2.4e-4 of a step
    const double s = 0.5 * (in + out);
    const double c = chip_at(s);
    if (c > 0.0) {
      in = s;
      chip_in = c;
    } else {
      out = s;
    }
  }
  // The chip at the contact against the chip at the step's end (entering) or start (leaving): 1
  // where the tooth meets a free edge with its full chip (the jump to resolve), 0 where the chip
  // grows from or shrinks to nothing (the step's samples already follow it).
  const double ratio = chip > 0.0 ? std::clamp(chip_in / chip, 0.0, 1.0) : 0.0;
  const double tau = (1.0 - 0.5 * (in + out)) * h;
  // The jump, ratio f, acts from the contact on (entering), or is taken back from then on
  // (leaving: the hold carried the force on past the contact); the rest of the force changes
  // continuously and the step's samples follow it as before.
  structure_.add_force_since(ratio * f, tau);
  *jump = *jump + ratio * f;
}

double Simulator::chip_before(Vec2 tcp, Vec2 e0, Vec2 e, Vec2 dir, Observer me) const noexcept {
  if (general_) return grid_chip(tcp, e0, e, dir, me, true);
  // As cut_tooth decides it (the arc scheme): the boundary as this tooth saw it before its pass.
  const double boundary = s_->field.boundary_at(e.y, me).x_start;
  return single_in_material(boundary, e.x) ? (e.x - boundary) * std::abs(dir.x) : 0.0;
}

// The single field's tooth for the end-mill pipeline: cut_tooth, called rather than inlined once
// more.
double Simulator::cut_tooth_wide(const StepContext& ctx, int j, Vec2 e0, Vec2 e1, Vec2 dir0, Vec2 dir1, double phi0,
                                 std::uint32_t* cutting) noexcept {
  return cut_tooth(ctx, j, e0, e1, dir0, dir1, phi0, cutting);
}

double Simulator::cut_tooth(const StepContext& ctx, int j, Vec2 e0, Vec2 e1, Vec2 dir0, Vec2 dir1,
                            double phi0, std::uint32_t* cutting) noexcept {
  const double tol = model_.tolerance;
  const Observer me{j, spindle_.total()};
  std::size_t& hint = s_->hint[j];  // lower_bound of the previous edge position, e0
  double chip_sum = 0.0;
  std::uint32_t cut = 0;
  SurfacePoint before;
  if (ctx.arc && ctx.dphi < 0.5 * kPi) {
    // The usual arc step. The searches start from the previous edge's dexel index and walk over
    // the swept dexels only; they end at the new edge's index, where the material boundary is
    // taken as this tooth sees it. The removal does not change that boundary: the dexels it cuts
    // are then this tooth's own current pass, seen as they were before.
    if ((dir0.x >= 0.0) == (dir1.x >= 0.0)) {
      // One piece, on which the edge moves monotonically in y.
      const DexelRange r = s_->field.sweep(e0.y, e1.y, tol, &hint);
      before = s_->field.boundary_from(hint, e1.y, me);
      cut = arc_piece(ctx, 0.0, 1.0, e0.y, e1.y, dir0, dir1, dir0.x + dir1.x >= 0.0, me, r);
    } else {
      // The edge passes phi = +-pi/2 (dir.x changes sign), where it turns in y: two pieces, split
      // at the apex, each crossing each dexel once. The angle to the apex has sine |dir0.x|.
      const double side = dir0.y + dir1.y >= 0.0 ? 1.0 : -1.0;  // the top or the bottom
      const double sin_apex = std::min(std::abs(dir0.x), 1.0);
      const double to_apex = step_asin(sin_apex, ctx.short_asin);
      const double s_apex = std::min(to_apex * ctx.inv_dphi, 1.0);
      const double y_apex = ctx.tcp0.y + s_apex * ctx.dT.y + side * tool_.radius;
      const Vec2 apex{0.0, side};
      const DexelRange r0 = s_->field.sweep(e0.y, y_apex, tol, &hint);
      const DexelRange r1 = s_->field.sweep(y_apex, e1.y, tol, &hint);
      before = s_->field.boundary_from(hint, e1.y, me);
      cut = arc_piece(ctx, 0.0, s_apex, e0.y, y_apex, dir0, apex, dir0.x >= 0.0, me, r0) +
            arc_piece(ctx, s_apex, 1.0, y_apex, e1.y, apex, dir1, dir1.x >= 0.0, me, r1);
    }
  } else {
    before = s_->field.boundary_at(e1.y, me, &hint);
    if (ctx.arc) {
      cut = remove_along_arc_general(ctx, phi0, me);
    } else {
      cut = remove_along_chord(ctx, e0, e1, me, hint, &chip_sum);
    }
  }
  const double boundary = before.x_start;
  const bool in_material = single_in_material(boundary, e1.x);
  *cutting += cut;

  // Adaptive resolution: the edge is in material but no dexel lost any, so the path ran between
  // two dexels. Insert one at the edge, unless one is already there (docs/paper-notes.md item 2).
  if (cut == 0 && in_material) {
    const std::size_t n = s_->field.size();
    const bool near_lower = hint > 0 && hint - 1 < n && e1.y - s_->field.y(hint - 1) <= tol;
    const bool near_upper = hint < n && s_->field.y(hint) - e1.y <= tol;
    if (!near_lower && !near_upper) {
      if (!s_->field.insert(e1.y, {e1.x, ctx.tcp1.y, ctx.drift}, before, me)) {
        step_flags_ |= flag::capacity_reached;
      }
    }
  }

  if (model_.scheme == Scheme::paper) {
    // Eq. (6) as a mean over the cutting dexels; a step that cut none holds the previous chip
    // while the edge is in material (docs/paper-notes.md items 1 and 3).
    if (cut > 0) return chip_sum / cut;
    return in_material ? s_->chip[j] : 0.0;
  }
  // Chip at the edge's current position: the truncated length of a dexel there, projected on
  // the direction from the tool centre to the edge (Eq. 6 evaluated at e_{j,n}).
  return in_material ? (e1.x - boundary) * std::abs(dir1.x) : 0.0;
}

std::uint32_t Simulator::remove_along_chord(const StepContext& ctx, Vec2 e0, Vec2 e1, Observer me,
                                            std::size_t hint, double* chip_sum) noexcept {
  const Vec2 tcp0 = ctx.tcp0, tcp1 = ctx.tcp1;
  const double tol = model_.tolerance;
  const double x_end = s_->field.x_end();
  const DexelRange r = s_->field.range(std::min(e0.y, e1.y) - tol, std::max(e0.y, e1.y) + tol, &hint);
  const double path_length = norm(e1 - e0);
  const double tol_mu = path_length > 0.0 ? tol / path_length : 0.0;
  std::uint32_t count = 0;
  for (std::size_t i = r.begin; i < r.end; ++i) {
    if (s_->field.empty(i)) continue;
    const double yi = s_->field.y(i);
    const double xb = s_->field.x_start(i);
    const LineIntersection hit = intersect_lines({xb, yi}, {x_end, yi}, e0, e1, tol);  // Eq. (4)
    if (hit.kind == LineIntersection::Kind::parallel) continue;
    if (hit.mu < -tol_mu || hit.mu > 1.0 + tol_mu) continue;  // Eq. (5), path side
    const double cx = xb + hit.lambda * (x_end - xb);
    if (cx <= xb + tol) continue;  // lambda < 0: the edge is in front of the material
    // lambda > 1 (beyond the dexel's end) removes the rest of the dexel.
    const double mu = std::clamp(hit.mu, 0.0, 1.0);
    const Vec2 c{cx, yi};
    const Vec2 radial = c - tcp1;
    const double rn = norm(radial);
    if (rn > 0.0) *chip_sum += std::abs(radial.x * (std::min(cx, x_end) - xb)) / rn;  // Eq. (6)
    s_->field.cut(i, cx, tcp0.y + mu * (tcp1.y - tcp0.y), ctx.drift, me);
    ++count;
  }
  return count;
}

std::uint32_t Simulator::arc_piece(const StepContext& ctx, double sa, double sb, double ya,
                                   double yb, Vec2 dir_a, Vec2 dir_b, bool front, Observer me,
                                   DexelRange r) noexcept {
  const double tol = model_.tolerance;
  const double radius = tool_.radius;
  const Vec2 tcp0 = ctx.tcp0, dT = ctx.dT;
  // Upper bound of the edge's x on this piece: cos(phi) is monotone on a piece unless a front
  // piece passes phi = 0, so x is at most T_x,max + R max(cos at the ends), or T_x,max + R. Dexels
  // starting beyond it cannot be reached and are passed over before any square root. An empty
  // dexel starts at x_end: one comparison with the smaller limit passes over both.
  const bool passes_zero = front & (dir_a.y < 0.0) & (dir_b.y > 0.0);
  const double x_reach = tcp0.x + std::max(sa * dT.x, sb * dT.x) +
                         radius * (passes_zero ? 1.0 : std::max(dir_a.x, dir_b.x)) + tol;
  const double x_limit = std::min(x_reach, s_->field.x_end());
  const double sign = 2.0 * static_cast<double>(front) - 1.0;  // front branch: cos(phi) >= 0
  const double inv_radius = 1.0 / radius;

  // The crossing of dexel i: sin(phi) = (y_i - T_y(s)) / R on this branch, and s from the angle
  // turned since dir_a. When the centre moves in y, T_y depends on s: start from the linear
  // estimate and iterate once more.
  const auto crossings = [&](auto moving_y) __attribute__((always_inline)) {
    constexpr bool kMovingY = decltype(moving_y)::value;
    const double dy_piece = yb - ya;
    const double s_per_y = (kMovingY && dy_piece != 0.0) ? (sb - sa) / dy_piece : 0.0;
    std::uint32_t count = 0;
    for (std::size_t i = r.begin; i < r.end; ++i) {
      const double xs = s_->field.x_start(i);
      if (xs >= x_limit) continue;
      const double yi = s_->field.y(i);
      double s = kMovingY ? clamp_to(sa + (yi - ya) * s_per_y, sa, sb) : sa;
      double c = 0.0;
      bool reachable = true;
      for (int it = 0; it < (kMovingY ? 2 : 1); ++it) {
        const double q = (yi - (tcp0.y + s * dT.y)) * inv_radius;
        if (std::abs(q) > 1.0 + 1e-12) {
          reachable = false;
          break;
        }
        const double qc = clamp_to(q, -1.0, 1.0);
        c = sign * std::sqrt(1.0 - qc * qc);
        const double sin_d = clamp_to(dir_a.x * qc - dir_a.y * c, -1.0, 1.0);  // from dir_a
        s = clamp_to(sa + step_asin(sin_d, ctx.short_asin) * ctx.inv_dphi, sa, sb);
      }
      if (!reachable) continue;
      const double cx = tcp0.x + s * dT.x + radius * c;
      if (cx <= xs + tol) continue;
      if constexpr (kMovingY) {
        // The last iteration moved s: the recorded arc's offset is recomputed for the centre at s.
        s_->field.cut(i, cx, tcp0.y + s * dT.y, ctx.drift, me);
      } else {
        // With the centre fixed in y, R |c| is exactly the recorded arc's offset R cos(psi_i).
        s_->field.cut(i, cx, tcp0.y, ctx.drift, radius * std::abs(c), me);
      }
      ++count;
    }
    return count;
  };
  return dT.y != 0.0 ? crossings(std::true_type{}) : crossings(std::false_type{});
}

std::uint32_t Simulator::remove_along_arc_general(const StepContext& ctx, double phi0,
                                                  Observer me) noexcept {
  // Steps that turn the spindle by pi / 2 or more: split at every phi = pi/2 + k pi.
  const double tol = model_.tolerance;
  const double radius = tool_.radius;
  const Vec2 tcp0 = ctx.tcp0, dT = ctx.dT;
  const double dphi = ctx.dphi;
  const int iterations = dT.y != 0.0 ? 2 : 1;
  const double a0 = phi0 - kTwoPi * std::floor((phi0 + kPi) / kTwoPi);  // [-pi, pi)
  const double a1 = a0 + dphi;
  double split = 0.5 * kPi + kPi * (std::floor((a0 - 0.5 * kPi) / kPi) + 1.0);
  std::uint32_t count = 0;
  for (double pa = a0; pa < a1; split += kPi) {
    const double pb = std::min(split, a1);
    const double sa = (pa - a0) / dphi;
    const double sb = (pb - a0) / dphi;
    const double ya = tcp0.y + sa * dT.y + radius * std::sin(pa);
    const double yb = tcp0.y + sb * dT.y + radius * std::sin(pb);
    const double mid = 0.5 * (pa + pb);
    const bool front = std::cos(mid) >= 0.0;
    const double dy_piece = yb - ya;
    const DexelRange r = s_->field.range(std::min(ya, yb) - tol, std::max(ya, yb) + tol);
    for (std::size_t i = r.begin; i < r.end; ++i) {
      if (s_->field.empty(i)) continue;
      const double yi = s_->field.y(i);
      double s = std::abs(dy_piece) > 0.0 ? sa + (yi - ya) / dy_piece * (sb - sa) : sa;
      s = std::clamp(s, sa, sb);
      double phi = pa;
      bool reachable = true;
      for (int it = 0; it < iterations; ++it) {
        const double q = (yi - (tcp0.y + s * dT.y)) / radius;
        if (std::abs(q) > 1.0 + 1e-12) {
          reachable = false;
          break;
        }
        phi = std::asin(std::clamp(q, -1.0, 1.0));
        if (!front) phi = kPi - phi;
        phi += kTwoPi * std::round((mid - phi) / kTwoPi);
        phi = std::clamp(phi, pa, pb);
        s = (phi - a0) / dphi;
      }
      if (!reachable) continue;
      const double cx = tcp0.x + s * dT.x + radius * std::cos(phi);
      if (cx <= s_->field.x_start(i) + tol) continue;
      s_->field.cut(i, cx, tcp0.y + s * dT.y, ctx.drift, me);
      ++count;
    }
    pa = pb;
  }
  return count;
}

}  // namespace dexelmill
