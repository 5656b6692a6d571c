#include "dexelmill/simulator.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <tuple>
#include <type_traits>

#include "dexelmill/force_law.hpp"
#include "dexelmill/geometry.hpp"
#include "fast_math.hpp"
#include "parallel_dexels_sweep.hpp"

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

std::shared_ptr<const CompiledModel> CompiledModel::compile(const Model& model) {
  model.validate();
  auto c = std::make_shared<CompiledModel>();
  c->clockwise = model.clockwise;
  for (int cw = 0; cw < 2; ++cw) {
    const auto k = static_cast<std::size_t>(cw);
    c->given[k] = model;
    c->given[k].clockwise = cw != 0;
    c->frames[k] = Simulator::frame_of(c->given[k]);
    c->tools[k] = Tool::compile(c->frames[k].tool);
    c->shapes[k] = c->frames[k].workpiece.shape();
  }
  const Model& f = c->frames[model.clockwise ? 1 : 0];
  const Tool& tool = c->tools[model.clockwise ? 1 : 0];
  const WorkpieceParams& w = f.workpiece;
  if (w.layered) {
    c->end_law = f.cutting.end_edges();
    // An end edge sampled once per cell of the height field.
    const double samples = std::ceil(f.tool.radius / w.spacing);
    c->end_samples = static_cast<std::size_t>(std::clamp(samples, double{kMinEndSamples}, double{kMaxEndSamples}));
    if (tool.corner > 0.0) {
      // One sample per cell along the edge's length, on each part.
      const auto count = [&](double length) {
        return static_cast<int>(std::clamp(std::ceil(length / w.spacing), double{kMinEndSamples}, double{kMaxEndSamples}));
      };
      if (tool.flat > 0.0) {
        const int n0 = count(tool.flat);
        for (int i = 0; i < n0; ++i) {
          c->bottom.push_back({1.0, 0.0, tool.flat / n0, true});
          c->bottom_rho.push_back((i + 0.5) * tool.flat / n0);
        }
      }
      const int n1 = count(0.5 * kPi * tool.corner);
      const double dk = 0.5 * kPi / n1;
      for (int i = 0; i < n1; ++i) {
        const double kappa = (i + 0.5) * dk;
        c->bottom.push_back({std::cos(kappa), std::sin(kappa), tool.corner * dk, false});
        c->bottom_rho.push_back(tool.flat + tool.corner * std::sin(kappa));
      }
      c->end_samples = c->bottom.size();
    }
  }
  return c;
}

Simulator::Simulator(const Model& model) : Simulator(CompiledModel::compile(model)) {}

Simulator::Simulator(std::shared_ptr<const CompiledModel> compiled) : compiled_(std::move(compiled)) {
  const std::size_t given = compiled_->clockwise ? 1 : 0;
  model_ = &compiled_->given[given];
  frame_ = &compiled_->frames[given];
  structure_.setup(frame_->structure, frame_->cycle_time(), frame_->steps_per_cycle_limit());
  tool_ = compiled_->tools[given];
  general_ = frame_->workpiece.general;
  layered_ = frame_->workpiece.layered;
  linear_law_ = frame_->cutting.linear();
  resolve_contact_ = frame_->resolve_contact && frame_->structure.kind != StructureKind::rigid &&
                     frame_->structure.integrator == Integrator::exact;
  plain_ = linear_law_ && !layered_ && frame_->tool.slices == 1 && frame_->tool.helix == 0.0 && !tool_.runout &&
           frame_->cutting.ka == 0.0;
  const WorkpieceParams& w = frame_->workpiece;
  const int n = layered_ ? static_cast<int>(w.layers.size()) - 1 : frame_->tool.slices;
  slices_.resize(static_cast<std::size_t>(n));
  if (general_) {
    grids_.resize(static_cast<std::size_t>(n));
    grids_[0].setup(compiled_->shapes[given], w.spacing, w.intervals, frame_->tool.radius, frame_->tool.teeth, frame_->tolerance);
    for (int k = 1; k < n; ++k) grids_[static_cast<std::size_t>(k)] = grids_[0];  // the same material (set-up only)
  } else {
    fields_.resize(static_cast<std::size_t>(n));
    for (ParallelDexels& m : fields_) m.setup(w, frame_->tool.radius, frame_->tolerance, frame_->scheme);
  }
  if (layered_) {
    layer_z_ = w.layers;
    // The height field's cells at the lines' spacing.
    floor_.setup(compiled_->shapes[given], w.z_bottom, w.z_top, w.spacing);
    if (tool_.corner > 0.0) floor_.set_bottom(tool_.flat, tool_.corner);
    end_chips_.assign(compiled_->end_samples, 0.0);
  }
  // What a saved state must match: every parameter of its model, the layout (its size, the slices
  // and teeth, the material model) and the state's version.
  for (int cw = 0; cw < 2; ++cw) {
    const Model& m = compiled_->given[static_cast<std::size_t>(cw)];
    std::uint64_t f = 0x44584d53u;  // "DXMS"
    for (const std::uint64_t v : {model_hash(m), static_cast<std::uint64_t>(state_capacity()),
                                  static_cast<std::uint64_t>(n), static_cast<std::uint64_t>(tool_.teeth),
                                  static_cast<std::uint64_t>(general_), static_cast<std::uint64_t>(layered_),
                                  static_cast<std::uint64_t>(kStateVersion)}) {
      f = (f ^ v) * 0x100000001b3ull;  // FNV-1a style mixing
    }
    fingerprints_[static_cast<std::size_t>(cw)] = f;
  }
  fingerprint_ = fingerprints_[given];
  reset();
}

bool Simulator::set_clockwise(bool cw) noexcept {
  if (cw == model_->clockwise) return true;
  if (st_.cut_any || st_.material_changed) return false;  // the material is no longer the initial one
  const std::size_t k = cw ? 1 : 0;
  // The initial material in the other frame, into the buffers of this set-up (same sizes).
  if (general_) {
    if (!grids_[0].rebuild(compiled_->shapes[k])) return false;
    for (std::size_t i = 1; i < grids_.size(); ++i) grids_[i].copy_state_from(grids_[0]);
    if (layered_ && !floor_.rebuild(compiled_->shapes[k])) return false;
  } else {
    for (ParallelDexels& m : fields_) m.rebuild(compiled_->frames[k].workpiece);
  }
  model_ = &compiled_->given[k];
  frame_ = &compiled_->frames[k];
  tool_ = compiled_->tools[k];
  fingerprint_ = fingerprints_[k];
  // The state, mirrored at y = 0: nothing was cut and the spindle has not turned, so the position,
  // the structure's state and the last output are all there is.
  const auto mirror = [](Vec2& v) { v.y = -v.y; };
  mirror(st_.u_prev);
  mirror(st_.tcp_prev);
  mirror(st_.held.last.force);
  mirror(st_.held.last.jump);
  mirror(st_.held.force_mean);
  structure_.mirror_y();
  // The edges where this frame's tool has them, as the steps since the placing call would have
  // left them (the spindle at its start, the centre at tcp_prev).
  const double c1 = st_.spindle.cos(), s1 = st_.spindle.sin();
  for (Slice& sl : slices_) {
    double cs = c1, sn = s1;
    if (sl.lag != 0.0) {
      const double cl = std::cos(sl.lag), sl_ = std::sin(sl.lag);
      cs = c1 * cl + s1 * sl_;
      sn = s1 * cl - c1 * sl_;
    }
    for (int j = 0; j < tool_.teeth; ++j) {
      const Vec2 dir = tool_.direction(j, cs, sn);
      sl.dir_prev[j] = dir;
      sl.edge_prev[j] = st_.tcp_prev + tool_.radius * dir;
      if (tool_.runout) sl.edge_prev[j] = sl.edge_prev[j] + tool_.offset(j, dir, c1, s1);
    }
  }
  return true;
}

// The state in a buffer: the fingerprint, then the plain parts whole (State, Structure::State,
// the slices' edges) and the materials' buffers; no list of members to keep.
static_assert(std::is_trivially_copyable_v<Structure::State>);

std::size_t Simulator::state_capacity() const noexcept {
  std::size_t n = sizeof(fingerprint_) + sizeof(State) + sizeof(Structure::State) + sizeof(std::uint64_t) +
                  slices_.size() * sizeof(Slice);
  for (const ParallelDexels& m : fields_) n += m.max_state_bytes();
  for (const DexelGrid& m : grids_) n += m.max_state_bytes();
  if (layered_) n += floor_.max_state_bytes();
  return n;
}

// Saving and loading walk the same parts (Io: StateWriter or StateReader).
template <class Io, class Self>
void Simulator::state_io(Io& io, Self& sim) noexcept {
  static_assert(std::is_trivially_copyable_v<State> && std::is_trivially_copyable_v<Slice>);
  io.value(sim.st_);
  if constexpr (std::is_same_v<Io, StateWriter>) {
    io.value(sim.structure_.state());
    io.vector(sim.slices_);
    for (const auto& m : sim.fields_) m.save(io);
    for (const auto& m : sim.grids_) m.save(io);
    if (sim.layered_) sim.floor_.save(io);
  } else {
    Structure::State structure;
    io.value(structure);
    sim.structure_.set_state(structure);
    io.vector(sim.slices_);
    for (auto& m : sim.fields_) m.load(io);
    for (auto& m : sim.grids_) m.load(io);
    if (sim.layered_) sim.floor_.load(io);
  }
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
  // A damaged buffer could claim fewer slices than the set-up has (the materials are one per slice).
  if (!r.ok() || r.size() != size || slices_.size() != fields_.size() + grids_.size()) {
    reset();
    return Result::invalid_input;
  }
  return Result::ok;
}

Result Simulator::copy_state_from(const Simulator& o) noexcept {
  if (o.fingerprint_ != fingerprint_) return Result::invalid_input;
  st_ = o.st_;  // the plain parts by assignment; the buffers within their fixed capacity
  structure_.set_state(o.structure_.state());
  for (std::size_t k = 0; k < slices_.size(); ++k) slices_[k] = o.slices_[k];
  for (std::size_t k = 0; k < fields_.size(); ++k) fields_[k].copy_state_from(o.fields_[k]);
  for (std::size_t k = 0; k < grids_.size(); ++k) grids_[k].copy_state_from(o.grids_[k]);
  if (layered_) floor_.copy_state_from(o.floor_);
  return Result::ok;
}

void Simulator::reset() noexcept {
  slices_.resize(fields_.size() + grids_.size());  // one per material (a refused load may have shrunk it)
  for (ParallelDexels& m : fields_) m.reset();
  for (DexelGrid& m : grids_) m.reset();
  if (layered_) floor_.reset();
  for (Slice& sl : slices_) {
    sl.chip.fill(0.0);
    sl.width = 0.0;
    sl.lag = 0.0;
  }
  st_.placed = false;
  st_.spindle.reset();
  st_.steps = 0;
  st_.cycles = 0;
  st_.chip.fill(0.0);
  st_.held = {};
  st_.halted = 0;
  st_.depth_prev = 0.0;
  st_.cut_any = false;
  st_.material_changed = false;
}

std::size_t Simulator::state_bytes() const noexcept {
  std::size_t bytes = sizeof(*this) + slices_.size() * sizeof(Slice) + fields_.size() * sizeof(ParallelDexels) +
                      grids_.size() * sizeof(DexelGrid);
  for (const ParallelDexels& m : fields_) bytes += m.bytes();
  for (const DexelGrid& m : grids_) bytes += m.bytes();
  bytes += floor_.bytes() + end_chips_.capacity() * sizeof(double);
  return bytes;
}

double Simulator::volume() const noexcept {
  return layered_ ? floor_.volume() : 0.0;
}

void Simulator::slice_geometry(int k, double depth, double* width, double* lag) const noexcept {
  if (layered_) {
    const double z_lo = layer_z_[static_cast<std::size_t>(k)], z_hi = layer_z_[static_cast<std::size_t>(k) + 1];
    const double tip = frame_->workpiece.z_top - depth;
    // The side edges start at the corner's top (a ball or bull nose: tip + corner; below, the
    // corner's edges cut on the height field).
    const double lo = std::max(z_lo, tip + tool_.corner);
    *width = std::max(0.0, z_hi - lo);
    // The middle of the part in cut (or of the layer, not in cut) above the tip.
    const double mid = *width > 0.0 ? 0.5 * (lo + z_hi) : 0.5 * (z_lo + z_hi);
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
  st_.tcp_prev = tcp;
  st_.u_prev = u;
  st_.tip_depth = depth;
  st_.floor_bound = std::numeric_limits<double>::infinity();  // nothing known of the cells under the disc
  st_.side_centre = tcp;
  st_.end_window = false;
  for (int k = 0; k < slices(); ++k) {
    Slice& sl = slices_[static_cast<std::size_t>(k)];
    double width = 0.0, lag = 0.0;
    slice_geometry(k, depth, &width, &lag);
    const double c = std::cos(lag), sn = -std::sin(lag);  // turned back by the lag
    for (int j = 0; j < tool_.teeth; ++j) {
      sl.dir_prev[j] = tool_.direction(j, c, sn);
      const Vec2 o = tool_.runout ? tool_.offset(j, sl.dir_prev[j], 1.0, 0.0) : Vec2{};
      sl.edge_prev[j] = tcp + o + tool_.radius * sl.dir_prev[j];
    }
    sl.chip.fill(0.0);
    sl.lag = lag;
    sl.width = 0.0;  // layered: enter_layers() checks where the tip starts
  }
  for (ParallelDexels& m : fields_) m.place();
  st_.chip.fill(0.0);
  st_.placed = true;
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
  st_.step_flags = 0;
  Vec2 force_sum{};
  double torque_sum = 0.0, fz_sum = 0.0;
  StepForce last{};
  int n = 0;
  if (!st_.placed) {
    place(u, in.depth);
    if (st_.halted == 0) st_.halted |= check_motion(u, in.depth, true);
    if (layered_ && st_.halted == 0) st_.halted |= enter_layers(u, in.depth, true);  // placed at a depth
  } else {
    if (st_.halted == 0) st_.halted |= check_motion(u, in.depth, st_.depth_prev <= 0.0);
    // Layers of a 2.5D workpiece: a depth that rises brings the tip into the layers below.
    if (layered_ && st_.halted == 0) st_.halted |= enter_layers(u, in.depth, false);
    // One planar layer: a depth of cut that steps up over the workpiece would put the new, deeper
    // layer under material the model already counts as cut. A ramp (LinuxCNC's depth_ramp.ngc
    // rises by 1 um per 1 ms cycle) stays far below 1 % of the depth per cycle.
    // The general workpiece has its one layer only once something is cut: before that the tool
    // may go down anywhere its disc meets no material (a pre-drilled hole, beside the block).
    if (!layered_ && st_.halted == 0 && st_.depth_prev > 0.0 && in.depth > 1.01 * st_.depth_prev + model_->tolerance &&
        over_workpiece(u)) {
      const bool down_in_air = general_ && !st_.cut_any && grid().overlap(st_.tcp_prev, tool_.radius) <=
                                                            kEntryMarginOfRadius * tool_.radius + model_->tolerance;
      if (!down_in_air) st_.halted |= flag::path_not_representable;
    }
    const double omega = in.spindle_rpm * kTwoPi / 60.0;
    const double cycle = model_->cycle_time();
    // The general workpiece's removal holds up to kMaxFeedPerToothOfRadius: the commanded advance
    // over the smallest pitch (a whole turn for one tooth).
    if (st_.halted == 0 && general_ && in.depth > 0.0 && omega > 0.0 && over_workpiece(u) &&
        norm(u - st_.u_prev) * tool_.min_pitch / (omega * cycle) >
            (1.0 + 1e-6) * kMaxFeedPerToothOfRadius * tool_.radius) {
      st_.halted |= flag::feed_per_tooth_too_large;
    }
    // Halted: the tool follows the command, but nothing is cut.
    const double depth = st_.halted != 0 ? 0.0 : in.depth;
    n = model_->substeps;
    if (model_->max_angle_per_step > 0.0) {
      const double wanted = std::ceil(omega * cycle / model_->max_angle_per_step);
      if (wanted > model_->max_substeps) {
        n = model_->max_substeps;
        st_.step_flags |= flag::substeps_limited;
      } else if (wanted > n) {
        n = static_cast<int>(wanted);
      }
    }
    const double h = cycle / n;
    for (int k = 1; k <= n; ++k) {
      const double w = static_cast<double>(k) / n;
      const Vec2 uk = (k == n) ? u : st_.u_prev + w * (u - st_.u_prev);
      const double tip_depth = st_.halted != 0 ? 0.0 : (k == n) ? in.depth : st_.depth_prev + w * (in.depth - st_.depth_prev);
      last = step(uk, omega, depth, tip_depth, h, n);
      st_.cut_any = st_.cut_any || last.cutting_dexels > 0;
      force_sum = force_sum + last.force;
      torque_sum += last.torque;
      fz_sum += last.fz;
      if (step_log_ != nullptr && static_cast<std::size_t>(k - 1) < step_log_capacity_) {
        step_log_[k - 1] = {(static_cast<double>(st_.cycles) + w) * cycle, last.force.x,
                            mirror_y() * last.force.y, last.torque, st_.spindle.angle()};
      }
    }
    force_sum = (1.0 / n) * force_sum;
    torque_sum /= n;
    fz_sum /= n;
    st_.u_prev = u;
    ++st_.cycles;
    if (st_.halted == 0 && omega == 0.0) st_.halted |= check_standing(in.depth);
    st_.halted |= st_.step_flags & flag::intervals_exhausted;
  }
  st_.depth_prev = in.depth;

  st_.step_flags |= st_.halted;
  st_.held = {last, force_sum, torque_sum, fz_sum, st_.step_flags, static_cast<std::uint32_t>(n)};
  write_output(out);
  if (st_.halted != 0) return Result::halted;
  return (st_.step_flags & flag::capacity_reached) ? Result::capacity_reached : Result::ok;
}

std::uint32_t Simulator::check_motion(Vec2 u, double depth, bool entering) const noexcept {
  if (!(depth > 0.0)) return 0;  // nothing is cut without a depth of cut
  const double r = tool_.radius;
  const double tol = model_->tolerance;
  const Vec2 a = st_.u_prev;  // place() has set it on the first cycle
  if (!over_workpiece(u)) return 0;
  if (general()) {
    // Layered: each layer's entry is checked by enter_layers().
    if (layered_) return 0;
    // Any planar motion; the cut must start beside the material, not in it (a plunge is not a
    // planar cut).
    if (entering && grid().overlap(st_.tcp_prev, r) > kEntryMarginOfRadius * r + tol) {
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
    if (fields_[0].entry_reach(st_.tcp_prev, r) > kEntryMarginOfRadius * r + tol) return flag::path_not_representable;
  }
  return 0;
}

std::uint32_t Simulator::placement_conflict(double depth) const noexcept {
  if (!st_.placed || !(depth > 0.0) || !over_workpiece(st_.u_prev)) return 0;
  // The rule a cut's first cycle applies (check_motion, enter_layers): the disc, at the depth,
  // may reach into material by at most kEntryMarginOfRadius of its radius.
  const double r = tool_.radius;
  double reach = 0.0;
  for (int k = 0; k < slices(); ++k) {
    double width = 0.0, lag = 0.0;
    slice_geometry(k, depth, &width, &lag);
    if (width <= 0.0) continue;
    reach = std::max(reach, entry_reach(k, st_.tcp_prev, r));
  }
  return reach > kEntryMarginOfRadius * r + model_->tolerance ? flag::path_not_representable : 0;
}

bool Simulator::over_workpiece(Vec2 u) const noexcept {
  // The disc swept from st_.u_prev to u meets the workpiece's extent.
  const double r = tool_.radius;
  const Vec2 a = st_.u_prev;
  const WorkpieceParams& box = frame_->workpiece;  // the outline's bounding box for the general workpiece
  return std::max(a.x, u.x) + r > box.x_begin && std::min(a.x, u.x) - r < box.x_end &&
         std::max(a.y, u.y) + r > box.y_begin && std::min(a.y, u.y) - r < box.y_end;
}

std::uint32_t Simulator::enter_layers(Vec2 u, double depth, bool placing) noexcept {
  const double r = tool_.radius;
  const double tol = model_->tolerance;
  // A ball or bull nose placed with material above its corner's surface (below the layers' reach).
  if (placing && tool_.corner > 0.0 && depth > 0.0 &&
      floor_.intrusion(st_.tcp_prev, frame_->workpiece.z_top - depth) > kEntryMarginOfRadius * r + tol) {
    return flag::path_not_representable;
  }
  for (int k = 0; k < slices(); ++k) {
    Slice& sl = slices_[static_cast<std::size_t>(k)];
    double width = 0.0, lag = 0.0;
    slice_geometry(k, depth, &width, &lag);
    const bool entering = width > 0.0 && sl.width <= 0.0;
    sl.width = width;
    if (!entering || !over_workpiece(u)) continue;
    DexelGrid& grid = grids_[static_cast<std::size_t>(k)];  // layers are general workpieces
    if (grid.overlap(st_.tcp_prev, r) <= kEntryMarginOfRadius * r + tol) continue;  // in air
    if (placing) return flag::path_not_representable;  // the tool placed inside the block
    bool overflow = false;
    grid.clear_disc(st_.tcp_prev, r, Observer{-1, st_.spindle.total()}, &overflow);
    st_.material_changed = true;
    if (overflow) return flag::intervals_exhausted;
  }
  return 0;
}

std::uint32_t Simulator::check_standing(double depth) const noexcept {
  if (!(depth > 0.0)) return 0;
  if (layered_ && tool_.corner > 0.0 &&
      floor_.intrusion(st_.tcp_prev, frame_->workpiece.z_top - depth) > model_->tolerance) {
    return flag::spindle_stopped_in_material;  // below the layers' reach
  }
  double overlap = 0.0;
  for (int k = 0; k < slices(); ++k) {
    double width = 0.0, lag = 0.0;
    slice_geometry(k, depth, &width, &lag);
    if (width <= 0.0) continue;
    overlap = std::max(overlap, this->overlap(k, st_.tcp_prev, tool_.radius));
  }
  return overlap > model_->tolerance ? flag::spindle_stopped_in_material : 0;
}

// Everything in an Output is the state after the last valid cycle, so a refused input can be
// answered with the same output without keeping a copy of it.
void Simulator::write_output(Output& out) const noexcept {
  if (!st_.placed) {  // nothing accepted since reset
    out = Output{};
    out.dexels = dexel_count();
    return;
  }
  // Back from the simulator's frame (mirrored for a clockwise spindle).
  const double m = mirror_y();
  out.t = static_cast<double>(st_.cycles) * model_->cycle_time();
  out.u_x = st_.u_prev.x;
  out.u_y = m * st_.u_prev.y;
  out.x = st_.tcp_prev.x;
  out.y = m * st_.tcp_prev.y;
  const Vec2 v = structure_.velocity();
  out.vx = v.x;
  out.vy = m * v.y;
  out.fx = st_.held.last.force.x;
  out.fy = m * st_.held.last.force.y;
  out.torque = st_.held.last.torque;
  out.fz = st_.held.last.fz;
  out.fx_mean = st_.held.force_mean.x;
  out.fy_mean = m * st_.held.force_mean.y;
  out.torque_mean = st_.held.torque_mean;
  out.spindle_angle = st_.spindle.angle();
  out.chip = st_.chip;
  double chip_max = 0.0;
  for (int j = 0; j < tool_.teeth; ++j) chip_max = std::max(chip_max, st_.chip[j]);
  out.chip_max = chip_max;
  out.dexels = dexel_count();
  out.cutting_dexels = st_.held.last.cutting_dexels;
  out.flags = st_.held.flags;
  out.steps = st_.steps;
  out.steps_in_cycle = st_.held.steps_in_cycle;
}

Simulator::StepForce Simulator::step(Vec2 u, double omega, double depth, double tip_depth, double h,
                                     int steps_in_cycle) noexcept {
  if (general_) {
    return plain_ ? step_pipeline<false>(grids_, u, omega, depth, tip_depth, h, steps_in_cycle)
                  : step_pipeline<true>(grids_, u, omega, depth, tip_depth, h, steps_in_cycle);
  }
  return plain_ ? step_pipeline<false>(fields_, u, omega, depth, tip_depth, h, steps_in_cycle)
                : step_pipeline<true>(fields_, u, omega, depth, tip_depth, h, steps_in_cycle);
}

void Simulator::cut_floor(StepForce& sf, Vec2 tcp0, Vec2 tcp1, double c0, double s0, double c1, double s1,
                          double dphi, double z0, double z1) noexcept {
  const double radius = tool_.radius;
  // What the edges sweep in the step they pass at the tip's height then: the middle of the step
  // on the whole (recorded at the step's end, a descent's chips would come out half a step's
  // descent short; 0.75 % in a plunge at 3 teeth, 3000 rev/min, 0.1 ms).
  const double z = 0.5 * (z0 + z1);
  const double tol = model_->tolerance;
  // The periphery first: what enters the disc is the side edges' (their forces come from the
  // layers). While the end edges idle it is swept once the centre has moved a quarter of a cell
  // (what enters meanwhile is lowered a little later: the cells are that coarse anyway).
  bool removed = false;
  const bool descends = z1 < std::max(st_.floor_bound, z) - tol;
  (void)tcp0;
  const Vec2 moved = tcp1 - st_.side_centre;
  if (descends || dot(moved, moved) > 0.0625 * floor_.cell() * floor_.cell()) {
    removed = floor_.sweep_side(st_.side_centre, tcp1, radius, z);
    st_.side_centre = tcp1;
    st_.floor_bound = std::max(st_.floor_bound, z);
  }
  // The end edges cut only where a cell under the disc is above the tip: idle otherwise (a side
  // cut at a constant depth, a retract).
  if (!descends) {
    end_edges_idle(removed);
    return;
  }
  const double total_now = st_.spindle.total();
  open_end_window(total_now, dphi, z);
  st_.window_max = std::max(st_.window_max, z);
  // Then each end edge: its axial chip along it at the step's end, the material as it met it
  // before its pass, then the sector it swept lowered to the tip. Runout moves the side edges
  // only; the end edges turn about the spindle axis.
  const std::span<double> chips(end_chips_);
  const double dr = radius / static_cast<double>(chips.size());
  const double total = st_.spindle.total();
  for (int j = 0; j < tool_.teeth; ++j) {
    const Vec2 dir0 = tool_.direction(j, c0, s0);
    const Vec2 dir1 = tool_.direction(j, c1, s1);
    const Observer me{j, total};
    floor_.end_chips(tcp1, dir1, radius, z1, me, chips);
    double tangential = 0.0, thrust = 0.0, torque = 0.0;
    for (std::size_t i = 0; i < chips.size(); ++i) {
      if (chips[i] <= 0.0) continue;
      const ToothForce f = linear_law_ ? tooth_force(compiled_->end_law, dr, chips[i]) : tooth_force_kienzle(compiled_->end_law, dr, chips[i]);
      tangential += f.tangential;
      thrust += f.radial;
      torque += (static_cast<double>(i) + 0.5) * dr * f.tangential;
    }
    // The tangential force opposes the edge's motion, perpendicular to it (Eq. 8 without a radial
    // part); the thrust pushes the tool away from the floor, up.
    sf.force = sf.force + to_xy(dir1, {0.0, tangential});
    sf.torque += torque;
    sf.fz += thrust;
    removed = floor_.sweep_end(tcp1, dir0, dir1, dphi, radius, z, me) || removed;
  }
  // After a whole turn of sweeping every cell under the disc is at or below the window's highest
  // tip (each tooth passed over all of it; what entered meanwhile came in at the tip).
  close_end_window_after_turn(total_now, z);
  if (removed) st_.material_changed = true;
}

void Simulator::cut_profile(StepForce& sf, Vec2 tcp0, Vec2 tcp1, double c0, double s0, double c1, double s1,
                            double dphi, double z0, double z1) noexcept {
  const double radius = tool_.radius;
  const double tol = model_->tolerance;
  // As cut_floor, recorded at the step's middle: the tip's height and, since the corner cuts
  // sideways too, the centre's position (each cell is lowered to the surface the edge left
  // when it passed it, on the whole half a step before the step's end).
  const double z = 0.5 * (z0 + z1);
  const Vec2 mid = 0.5 * (tcp0 + tcp1);
  bool removed = false;
  // The periphery: what enters the disc above the corner's top is the side edges' (the layers).
  // floor_bound: no cell under the disc is higher; the corner's edges idle while the tip is at or
  // above it (in the air, over a floor cut lower).
  const Vec2 moved = tcp1 - st_.side_centre;
  double entered = -std::numeric_limits<double>::infinity();  // the highest cell that entered the disc
  if (dot(moved, moved) > 0.0625 * floor_.cell() * floor_.cell()) {
    removed = floor_.sweep_side(st_.side_centre, tcp1, radius, z + tool_.corner, &entered);
    st_.side_centre = tcp1;
    st_.floor_bound = std::max(st_.floor_bound, entered);
  }
  if (!(z1 < st_.floor_bound - tol)) {
    end_edges_idle(removed);
    return;
  }
  const double total_now = st_.spindle.total();
  open_end_window(total_now, dphi, -std::numeric_limits<double>::infinity());
  st_.window_max = std::max(st_.window_max, entered);  // it may enter where the teeth have passed
  // Each edge: its chips at the step's end, the material as it met it before its pass, then the
  // sector it swept lowered to the tool's surface.
  const std::span<double> chips(end_chips_);
  const ForceLaw& side_law = model_->cutting;
  for (int j = 0; j < tool_.teeth; ++j) {
    const Vec2 dir0 = tool_.direction(j, c0, s0);
    const Vec2 dir1 = tool_.direction(j, c1, s1);
    const Observer me{j, total_now};
    floor_.profile_chips(tcp1, dir1, z1, me, compiled_->bottom_rho, chips);
    double tangential = 0.0, radial = 0.0, thrust = 0.0, torque = 0.0;
    for (std::size_t i = 0; i < chips.size(); ++i) {
      if (chips[i] <= 0.0) continue;
      const CompiledModel::BottomSample& b = compiled_->bottom[i];
      // The chip normal to the surface and the edge's length: their product is the axial chip
      // times the radial width the sample stands for (the chip's cross-section).
      const ForceLaw& law = b.flat ? compiled_->end_law : side_law;
      const double h = chips[i] * b.cos_kappa;
      const ToothForce f = linear_law_ ? tooth_force(law, b.ds, h) : tooth_force_kienzle(law, b.ds, h);
      tangential += f.tangential;
      radial += f.radial * b.sin_kappa;  // the normal force: towards the axis, and up
      thrust += f.radial * b.cos_kappa;
      torque += compiled_->bottom_rho[i] * f.tangential;
    }
    sf.force = sf.force + to_xy(dir1, {radial, tangential});
    sf.torque += torque;
    sf.fz += thrust;
    removed = floor_.sweep_end(mid, dir0, dir1, dphi, radius, z, me, &st_.window_max) || removed;
  }
  // After a whole turn every cell under the disc was swept: none is higher than the highest seen.
  close_end_window_after_turn(total_now, -std::numeric_limits<double>::infinity());
  if (removed) st_.material_changed = true;
}

// kTool: the tool of a real end mill (slices, helix, runout, layers, Kienzle's law); false is the
// paper's straight-fluted disc, one layer and the linear law, compiled without any of it.
template <bool kTool, class W>
Simulator::StepForce Simulator::step_pipeline(std::vector<W>& material, Vec2 u, double omega, double depth,
                                              double tip_depth, double h, int steps_in_cycle) noexcept {
  // Kinematics: spindle angle and tool-centre position at the end of the step.
  const double dphi = omega * h;
  if (tool_.teeth > 1 && dphi > tool_.min_pitch) st_.step_flags |= flag::step_exceeds_pitch;
  const double theta0 = st_.spindle.angle();
  st_.spindle.turn(dphi);
  const double c1 = st_.spindle.cos();
  const double s1 = st_.spindle.sin();
  const Vec2 tcp1 = structure_.position(u);

  // Cutting and forces, tooth by tooth. What all teeth share is computed once.
  StepForce sf;
  const double radius = tool_.radius;
  StepContext ctx;
  ctx.tcp0 = st_.tcp_prev;
  ctx.tcp1 = tcp1;
  ctx.dT = tcp1 - st_.tcp_prev;
  ctx.dphi = dphi;
  ctx.inv_dphi = dphi > kMinArcAngle ? 1.0 / dphi : 0.0;
  ctx.drift = ctx.dT.x * ctx.inv_dphi;
  ctx.arc = model_->scheme == Scheme::arc && dphi > kMinArcAngle;
  ctx.short_asin = dphi <= kShortAsinAngle;
  // With no depth of cut (the tool above the workpiece) the edges move but nothing is removed;
  // a standing spindle removes nothing either (update() flags it when the tool is in material).
  // After an interval overflow (flag::intervals_exhausted) the material is no longer right: the
  // rest of the cycle cuts nothing, and update() halts.
  const bool cutting = depth > 0.0 && dphi > 0.0 && (st_.step_flags & flag::intervals_exhausted) == 0;
  const double total = st_.spindle.total();
  CutReport report;
  if constexpr (!kTool) {
    Slice& sl = slices_[0];
    W& m = material[0];
    for (int j = 0; j < tool_.teeth; ++j) {
      const Vec2 dir1 = tool_.direction(j, c1, s1);
      const Vec2 e1 = tcp1 + radius * dir1;
      double chip = 0.0;
      if (cutting) {
        chip = m.cut(ctx, {j, sl.edge_prev[j], e1, sl.dir_prev[j], dir1, theta0 + tool_.angle[j], {j, total}},
                     sl.chip[j], &report);
      }
      const ToothForce f = tooth_force(model_->cutting, depth, chip);  // Eq. (7)
      const Vec2 fxy = to_xy(dir1, f);                                // Eq. (8)
      if (resolve_contact_ && cutting && (chip > 0.0) != (sl.chip[j] > 0.0)) {
        const Vec2 f_contact =
            chip > 0.0 ? fxy : -1.0 * to_xy(sl.dir_prev[j], tooth_force(model_->cutting, depth, sl.chip[j]));
        resolve_contact(m, ctx, j, sl.dir_prev[j], chip > 0.0, std::max(chip, sl.chip[j]), f_contact, h, &sf.jump);
      }
      sl.chip[j] = chip;
      st_.chip[j] = chip;
      sl.edge_prev[j] = e1;
      sl.dir_prev[j] = dir1;
      sf.force = sf.force + fxy;
      sf.torque += radius * f.tangential;  // Eq. (9)
    }
  } else {
    const ForceLaw& law = model_->cutting;
    double c0 = 1.0, s0 = 0.0;  // the spindle angle at the step's start, for runout
    if (tool_.runout) {
      c0 = std::cos(theta0);
      s0 = std::sin(theta0);
    }
    for (int j = 0; j < tool_.teeth; ++j) st_.chip[j] = 0.0;
    for (int k = 0, nk = slices(); k < nk; ++k) {
      Slice& sl = slices_[static_cast<std::size_t>(k)];
      W& m = material[static_cast<std::size_t>(k)];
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
        lctx.arc = model_->scheme == Scheme::arc && lctx.dphi > kMinArcAngle;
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
          const ToothSweep t{j, sl.edge_prev[j], e1, sl.dir_prev[j], dir1, phi0, {j, total}};
          if constexpr (std::is_same_v<W, ParallelDexels>) {
            chip = m.cut_wide(tctx, t, sl.chip[j], &report);
          } else {
            chip = m.cut(tctx, t, sl.chip[j], &report);
          }
        }
        // Eq. (7), or Kienzle's law
        const auto force_of = [&](double c) {
          return linear_law_ ? tooth_force(law, width, c) : tooth_force_kienzle(law, width, c);
        };
        const ToothForce f = force_of(chip);
        const Vec2 fxy = to_xy(dir1, f);  // Eq. (8)
        if (resolve_contact_ && slice_cuts && (chip > 0.0) != (sl.chip[j] > 0.0)) {
          const Vec2 f_contact = chip > 0.0 ? fxy : -1.0 * to_xy(sl.dir_prev[j], force_of(sl.chip[j]));
          resolve_contact(m, tctx, j, sl.dir_prev[j], chip > 0.0, std::max(chip, sl.chip[j]), f_contact, h, &sf.jump);
        }
        sl.chip[j] = chip;
        st_.chip[j] = std::max(st_.chip[j], chip);
        sl.edge_prev[j] = e1;
        sl.dir_prev[j] = dir1;
        sf.force = sf.force + fxy;
        sf.torque += radius * f.tangential;  // Eq. (9)
        sf.fz += law.ka * width * chip;
      }
    }
    // The solid block: the end edges and the block's height field.
    if (layered_ && tip_depth > 0.0 && dphi > 0.0 && (st_.step_flags & flag::intervals_exhausted) == 0) {
      const double cd = std::cos(dphi), sd = std::sin(dphi);
      const double top = frame_->workpiece.z_top;
      if (tool_.corner > 0.0) {
        cut_profile(sf, ctx.tcp0, tcp1, c1 * cd + s1 * sd, s1 * cd - c1 * sd, c1, s1, dphi, top - st_.tip_depth,
                    top - tip_depth);
      } else {
        cut_floor(sf, ctx.tcp0, tcp1, c1 * cd + s1 * sd, s1 * cd - c1 * sd, c1, s1, dphi, top - st_.tip_depth,
                  top - tip_depth);
      }
    }
    st_.tip_depth = tip_depth;
  }
  sf.cutting_dexels = report.cutting;
  st_.step_flags |= report.flags;
  st_.tcp_prev = tcp1;

  // Structure: the force moves the tool for the next step.
  structure_.advance(u, sf.force, steps_in_cycle, sf.jump);

  ++st_.steps;
  return sf;
}

template <class W>
void Simulator::resolve_contact(const W& material, const StepContext& ctx, int j, Vec2 dir0, bool entering,
                                double chip, Vec2 f, double h, Vec2* jump) noexcept {
  // docs/paper-notes.md item 16. The edge on its arc at the fraction s of the step: the centre
  // moves along the step's chord, the direction turns by s dphi from dir0; the chip there as the
  // tooth saw the material before its pass. Bisection keeps `in` on the side of the material and
  // `out` on the other.
  const Observer me{j, st_.spindle.total()};
  const Vec2 e0 = ctx.tcp0 + tool_.radius * dir0;
  const auto chip_at = [&](double s) {
    const double a = s * ctx.dphi;
    const double ca = std::cos(a), sa = std::sin(a);
    const Vec2 dir{dir0.x * ca - dir0.y * sa, dir0.x * sa + dir0.y * ca};
    const Vec2 tcp = ctx.tcp0 + s * ctx.dT;
    return material.chip_before(tcp, e0, tcp + tool_.radius * dir, dir, me);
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

}  // namespace dexelmill
