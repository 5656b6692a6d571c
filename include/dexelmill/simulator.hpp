// The one entry point every adapter uses (Ruckig's update(input, output)): one call advances one
// cycle of `substeps` process steps. After construction nothing here allocates, throws, locks or
// prints; problems come back as a Result and as flags in the Output.
//
// A step is the pipeline   kinematics -> cutting (the workpiece) -> forces -> structure,
// written once over the Workpiece concept (workpiece.hpp): the paper's parallel dexels or the
// general grid, chosen at set-up.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "dexelmill/dexel_field.hpp"
#include "dexelmill/dexel_grid.hpp"
#include "dexelmill/height_field.hpp"
#include "dexelmill/io.hpp"
#include "dexelmill/model.hpp"
#include "dexelmill/parallel_dexels.hpp"
#include "dexelmill/spindle.hpp"
#include "dexelmill/structure.hpp"
#include "dexelmill/tool.hpp"
#include "dexelmill/workpiece.hpp"

#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
#define DEXELMILL_HOT_CLONES [[gnu::target_clones("arch=x86-64-v3", "default")]]
#else
#define DEXELMILL_HOT_CLONES
#endif

namespace dexelmill {

// How far (relative to the tool radius) a disc may reach into a dexel's material when it starts to
// cut (flag::path_not_representable): a re-plunge into the slot just cut finds the dexels up to
// one feed per tooth ahead of the tool's front, which this allows for feeds per tooth up to 1 %
// of the radius.
inline constexpr double kEntryMarginOfRadius = 0.01;
// Largest feed per tooth the general workpiece follows, as a fraction of the tool radius.
inline constexpr double kMaxFeedPerToothOfRadius = 0.2;
// Layered (2.5D) workpiece, the solid block: the end edges' axial chip is sampled at this many
// points along each edge per cell of the height field under it (at least kMinEndSamples).
inline constexpr int kMinEndSamples = 8;
inline constexpr int kMaxEndSamples = 256;


// The compiled model (MuJoCo's mjModel): everything a simulator derives from its Model at set-up
// and never changes - the model in both spindle frames (counter-clockwise [0] and mirrored at
// y = 0 [1], so that the direction can still be decided at the spindle's first turn), each
// frame's tool and outline, the end edges' force law and the bottom's sample points. Immutable and
// shared by every simulator built from it (Simulator(compiled), and every copy of a simulator):
// instances of one model hold their state and material only.
struct CompiledModel {
  // Validates the model (throws ConfigError) and compiles it.
  static std::shared_ptr<const CompiledModel> compile(const Model& model);

  // A ball- or bull-nose bottom (Tool::corner > 0): the points its edges are sampled at, over the
  // flat part at equal distances and over the corner at equal angles kappa (from the axis'
  // direction to the surface's normal); ds is the edge's length each stands for, m.
  struct BottomSample {
    double cos_kappa = 1.0, sin_kappa = 0.0, ds = 0.0;
    bool flat = true;  // the flat part: cutting.kt_end, kr_end; the corner: the side's kt, kr
  };

  std::array<Model, 2> given;   // the model as given, with Model::clockwise false [0] and true [1]
  std::array<Model, 2> frames;  // the model as the core works with it in each frame (frame_of)
  std::array<Tool, 2> tools;
  std::array<Outline, 2> shapes;
  bool clockwise = false;       // the given model's direction (the simulator's at construction)
  ForceLaw end_law;             // layered: the end edges' law
  std::vector<BottomSample> bottom;
  std::vector<double> bottom_rho;  // m, each sample's distance from the axis
  std::size_t end_samples = 0;     // layered: the end edges' samples (the scratch each simulator holds)
};

class Simulator {
 public:
  // Validates the model (throws ConfigError) and allocates everything the run will need.
  explicit Simulator(const Model& model);
  // A simulator of a compiled model: shares it (no copy of the model), allocates its own state and
  // material.
  explicit Simulator(std::shared_ptr<const CompiledModel> compiled);
  // The compiled model this simulator runs (shared with its copies and siblings).
  const std::shared_ptr<const CompiledModel>& compiled() const noexcept { return compiled_; }

  // Advances one cycle. The first call after construction or reset() only places the tool at the
  // commanded position (t = 0, no cutting).
  Result update(const Input& input, Output& output) noexcept;
  // Back to the initial workpiece and an unplaced tool; does not allocate.
  void reset() noexcept;
  // Optional: update() writes each process step of the cycle into buffer[0 .. capacity) (the
  // caller owns the memory; nullptr turns it off). Output::steps_in_cycle says how many.
  void set_step_log(StepRecord* buffer, std::size_t capacity) noexcept {
    step_log_ = buffer;
    step_log_capacity_ = capacity;
  }

  const Model& model() const noexcept { return *model_; }
  // After the placing call: flag::path_not_representable when a cut that started here, at
  // `depth` (m), would start inside the material (the disc reaches into it by more than
  // kEntryMarginOfRadius of the radius), else 0. Adapters check an initial placement with it.
  std::uint32_t placement_conflict(double depth) const noexcept;
  // The workpiece in the simulator's frame: for a clockwise spindle mirrored at y = 0 (see
  // Model::clockwise); mirror_y() maps between the frames.
  // With slices or layers: the lowest one's (field(k), grid(k) for the others).
  // The paper's field (not general()):
  const DexelField& field() const noexcept { return fields_[0].field(); }
  const DexelField& field(int k) const noexcept { return fields_[static_cast<std::size_t>(k)].field(); }
  // The general workpiece (general()), in the same frame.
  const DexelGrid& grid() const noexcept { return grids_[0]; }
  const DexelGrid& grid(int k) const noexcept { return grids_[static_cast<std::size_t>(k)]; }
  // The lowest slice's material area (m^2), either model.
  double area() const noexcept { return general_ ? grids_[0].area() : fields_[0].area(); }
  // Axial slices (a helical tool) or workpiece layers (2.5D): each with its own material.
  int slices() const noexcept { return static_cast<int>(slices_.size()); }
  // Layered (2.5D) workpiece: layer k spans [layer_bottom(k), layer_top(k)] (m).
  double layer_bottom(int k) const noexcept { return layer_z_[static_cast<std::size_t>(k)]; }
  double layer_top(int k) const noexcept { return layer_z_[static_cast<std::size_t>(k) + 1]; }
  // Material volume of a layered workpiece (m^3): its height field's (floor()).
  double volume() const noexcept;
  // The layered block's material as a height field (the end edges' material), in the simulator's
  // frame.
  const HeightField& floor() const noexcept { return floor_; }
  bool general() const noexcept { return frame_->workpiece.general; }
  bool layered() const noexcept { return layered_; }
  double mirror_y() const noexcept { return model_->clockwise ? -1.0 : 1.0; }
  const Tool& tool() const noexcept { return tool_; }
  // Memory held by the state, fixed at construction.
  std::size_t state_bytes() const noexcept;

  // The spindle's direction decided after construction (Process: the machine's first turn): the
  // simulator becomes the one a model with Model::clockwise = cw builds (its frame, its initial
  // material rebuilt into the buffers of the set-up, the position and the structure's state
  // mirrored), bit for bit. Only while nothing was cut and the spindle has not turned; false
  // otherwise (nothing changed). No allocation.
  bool set_clockwise(bool cw) noexcept;

  // The mutable state (MuJoCo's mjData): everything update() changes, so that a run can be forked,
  // rolled back (an FMU's get/set state) and checkpointed. None of these allocates or throws.
  // The most bytes save_state() writes, fixed at construction.
  std::size_t state_capacity() const noexcept;
  // Writes the state into buffer[0 .. size); returns the bytes written, 0 when size is too small.
  std::size_t save_state(void* buffer, std::size_t size) const noexcept;
  // Restores a state that a simulator of the same model saved: Result::ok, or invalid_input for
  // anything else (another model, a truncated or damaged buffer), after which the simulator is
  // reset().
  Result load_state(const void* buffer, std::size_t size) noexcept;
  // The state of another simulator of the same model (invalid_input otherwise, nothing changed).
  Result copy_state_from(const Simulator& other) noexcept;

 private:
  struct StepForce {
    Vec2 force{};
    double torque = 0.0;
    double fz = 0.0;
    std::uint32_t cutting_dexels = 0;
    Vec2 jump{};  // force of the teeth that entered the material in the step, less theirs that left
  };

  void place(Vec2 u, double depth) noexcept;
  // Slice k's engaged thickness (m) and its lag behind the tip (rad) at a depth of cut.
  void slice_geometry(int k, double depth, double* width, double* lag) const noexcept;
  // Layered workpiece: layers that the tip enters this cycle, with material under the disc, are
  // cleared there (the end edges cut it: a plunge, a ramp; their forces come from the height
  // field). The placing cycle (placing) halts instead: the tool cannot appear inside the block.
  // Halting flags.
  std::uint32_t enter_layers(Vec2 u, double depth, bool placing) noexcept;
  // The checks of flag::halting for one cycle from the commanded u_prev_ to u (before stepping),
  // and after it for a standing spindle. Return the halting flags found.
  std::uint32_t check_motion(Vec2 u, double depth, bool entering) const noexcept;
  std::uint32_t check_standing(double depth) const noexcept;
  bool over_workpiece(Vec2 u) const noexcept;
  void write_output(Output& out) const noexcept;

 public:
  // Dexel lines (general) or dexels (single) over all slices.
  std::uint32_t dexel_count() const noexcept {
    std::size_t n = 0;
    for (const ParallelDexels& m : fields_) n += m.dexel_count();
    for (const DexelGrid& m : grids_) n += m.dexel_count();
    return static_cast<std::uint32_t>(n);
  }

 private:
  // The single field's per-tooth path (ParallelDexels::cut) is inlined into the tooth loop.
  // On x86-64 the step is also compiled for x86-64-v3 (AVX2, FMA), chosen at load time where the
  // CPU has it: ~10 % faster; fused multiply-adds round differently in the last bit.
  // tip_depth: the tip's depth at the step's end (the cycle's depth interpolated), for the end edges.
  DEXELMILL_HOT_CLONES StepForce step(Vec2 u, double omega, double depth, double tip_depth, double h,
                                      int steps_in_cycle) noexcept;
  // The pipeline over the workpiece W (fields_ or grids_, one per slice).
  template <bool kTool, class W>
  [[gnu::always_inline]] inline StepForce step_pipeline(std::vector<W>& material, Vec2 u, double omega,
                                                        double depth, double tip_depth, double h,
                                                        int steps_in_cycle) noexcept;
  // The layered block's end edges over the step (the spindle from theta0 by dphi, the centre from
  // tcp0 to tcp1, the tip from z0 to z1): the periphery's and the end edges' removal from the height field,
  // and the end edges' forces into sf.
  void cut_floor(StepForce& sf, Vec2 tcp0, Vec2 tcp1, double c0, double s0, double c1, double s1, double dphi,
                 double z0, double z1) noexcept;
  // The end edges' window over the height field (State::end_window), shared by cut_floor and
  // cut_profile: idle (the tip at or above every cell under the disc) closes it; the first step
  // that cuts opens it at the step's start with `start_max` as its highest; a whole turn later the
  // highest seen bounds the cells under the disc (floor_bound) and a new window starts.
  void end_edges_idle(bool removed) noexcept {
    st_.end_window = false;
    if (removed) st_.material_changed = true;
  }
  void open_end_window(double total_now, double dphi, double start_max) noexcept {
    if (st_.end_window) return;
    st_.end_window = true;
    st_.window_start = total_now - dphi;
    st_.window_max = start_max;
  }
  void close_end_window_after_turn(double total_now, double restart_max) noexcept {
    if (total_now - st_.window_start < 2.0 * kPi) return;
    st_.floor_bound = st_.window_max;
    st_.window_start = total_now;
    st_.window_max = restart_max;
  }
  // The same for a ball- or bull-nose bottom: the corner's edges cut below the periphery's height
  // (tip + corner), each point at its local radius, on the height field.
  void cut_profile(StepForce& sf, Vec2 tcp0, Vec2 tcp1, double c0, double s0, double c1, double s1, double dphi,
                   double z0, double z1) noexcept;
  // Contact within the step (simulation.contact = "resolved"): tooth j entered the material
  // (entering: its chip was zero at the step's start and is not now) or left it within the step
  // just taken. The time of the contact is found on the edge's arc; the tooth's force `f` (N, its
  // force now for the chip `chip`, or minus its force at the step's start for the chip then)
  // acts on the structure from then to the step's end, in the part the chip at the contact makes
  // a jump (structure: add_force_since, and `jump` for the next step's hold).
  template <class W>
  void resolve_contact(const W& material, const StepContext& ctx, int j, Vec2 dir0, bool entering, double chip,
                       Vec2 f, double h, Vec2* jump) noexcept;
  // The material a check asks about: slice k's, either model.
  double entry_reach(int k, Vec2 c, double r) const noexcept {
    return general_ ? grids_[static_cast<std::size_t>(k)].entry_reach(c, r)
                    : fields_[static_cast<std::size_t>(k)].entry_reach(c, r);
  }
  double overlap(int k, Vec2 c, double r) const noexcept {
    return general_ ? grids_[static_cast<std::size_t>(k)].overlap(c, r)
                    : fields_[static_cast<std::size_t>(k)].overlap(c, r);
  }

  // The model as the core works with it: for a clockwise spindle mirrored at y = 0.
  static Model frame_of(const Model& model);
  friend struct CompiledModel;
  std::shared_ptr<const CompiledModel> compiled_;
  // Into *compiled_, for the direction in use: the model as given (clockwise: the direction
  // decided) and in the simulator's frame.
  const Model* model_ = nullptr;
  const Model* frame_ = nullptr;
  std::array<std::uint64_t, 2> fingerprints_{};
  Tool tool_;
  // One material per axial slice of the tool (or per workpiece layer): fields_ for the paper's
  // workpiece, grids_ for the general one (the other is empty), and each slice's edges.
  std::vector<ParallelDexels> fields_;
  std::vector<DexelGrid> grids_;
  // Layered: the layers' z boundaries, layer k from layer_z_[k] to layer_z_[k + 1] (m).
  std::vector<double> layer_z_;
  // Layered: the block as a height field (state: its cells) and the scratch of the end edges'
  // axial chips (set-up sized).
  HeightField floor_;
  std::vector<double> end_chips_;
  bool general_ = false;  // frame_.workpiece.general, at hand for the step
  bool layered_ = false;
  bool linear_law_ = true;
  bool resolve_contact_ = false;  // simulation.contact = "resolved" on a vibrating exact structure
  // The paper's tool: one slice, no helix, no runout, the linear law, no layers (step_pipeline).
  bool plain_ = true;
  Structure structure_;  // compiled at set-up; its state is Structure::State
  StepRecord* step_log_ = nullptr;
  std::size_t step_log_capacity_ = 0;
  std::uint64_t fingerprint_ = 0;  // the model and the state's layout: a saved state must match it
  static constexpr int kStateVersion = 3;  // raise when the saved state's contents change

  // ---- The state (MuJoCo's mjData): everything update() changes. ----
  // Plain data, each part one trivially copyable value (saved, loaded and copied whole: a member
  // added here is saved with the rest), beside the preallocated material buffers (fields_ or
  // grids_) and the structure's state (Structure::State).
  struct Held {  // what an Output needs from the last valid cycle beyond the state
    StepForce last{};
    Vec2 force_mean{};
    double torque_mean = 0.0;
    double fz_mean = 0.0;
    std::uint32_t flags = 0;
    std::uint32_t steps_in_cycle = 0;
  };
  struct State {
    bool placed = false;
    Spindle spindle;
    Vec2 u_prev{};       // commanded position at the end of the previous cycle
    Vec2 tcp_prev{};     // tool centre at the previous step
    std::array<double, kMaxTeeth> chip{};  // each tooth's largest over the slices
    std::uint64_t steps = 0;
    std::uint64_t cycles = 0;
    std::uint32_t step_flags = 0;
    std::uint32_t halted = 0;  // the halting flags raised since reset (sticky)
    double depth_prev = 0.0;   // depth of the previous cycle
    bool cut_any = false;      // material removed since reset
    bool material_changed = false;  // a layer's disc cleared by the end face since reset
    double tip_depth = 0.0;         // the tip's depth at the last step's end (layered: the end edges)
    // Layered: the height field's bookkeeping (cut_floor). floor_bound: no cell under the disc is
    // higher (m); the end edges idle while the tip is at or above it. side_centre: where the
    // periphery last swept. An end-edge window: from window_start (spindle angle) on, the end
    // edges swept at heights up to window_max; after a whole turn every cell under the disc is at
    // or below that.
    double floor_bound = 0.0;
    Vec2 side_centre{};
    bool end_window = false;
    double window_start = 0.0, window_max = 0.0;
    Held held{};
  };
  // Each slice's edges.
  struct Slice {
    std::array<Vec2, kMaxTeeth> edge_prev{};
    std::array<Vec2, kMaxTeeth> dir_prev{};     // unit vector to each edge at the previous step
    std::array<double, kMaxTeeth> chip{};
    double lag = 0.0;    // rad, the lag behind the tip at the previous step
    double width = 0.0;  // m, the thickness cut at the previous cycle
  };
  State st_;
  std::vector<Slice> slices_;  // sized at set-up
  template <class Io, class Self>
  static void state_io(Io& io, Self& sim) noexcept;
};

}  // namespace dexelmill
