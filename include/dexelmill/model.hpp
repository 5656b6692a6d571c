// The immutable model: every parameter of a simulation, checked once by validate() and never
// changed during a run (MuJoCo's mjModel). SI units throughout.
#pragma once

#include <cstdint>

#include <stdexcept>
#include <string>

#include "dexelmill/dexel_field.hpp"
#include "dexelmill/error.hpp"
#include "dexelmill/force_law.hpp"
#include "dexelmill/structure.hpp"
#include "dexelmill/tool.hpp"

namespace dexelmill {

// How a step turns edge motion into chip thickness.
enum class Scheme {
  // Paper section 2.1 as written: straight chords between step positions, chip = mean projection
  // over the dexels the chord cuts (Eq. 6), previous chip held in a step that inserts a dexel.
  paper,
  // Chords for material removal, but the chip is taken at the edge's position at the end of the
  // step (no half-step lag, docs/paper-notes.md item 6), against the reconstructed boundary.
  instant,
  // Default: the edge moves on its true arc (trochoid) between steps, so the surface it leaves is
  // the one a real tool leaves (no chord error, item 5), and the chip is taken as in `instant`.
  arc,
};

const char* to_string(Scheme scheme) noexcept;

// Most memory the general workpiece (DexelGrid) may take, bytes.
inline constexpr double kMaxGridBytes = 2.0e9;
// The smallest extent of the workpiece in x and y (m): workpiece.spacing's lower bound.
inline constexpr double kMinWorkpieceExtent = 1.0e-6;

struct Model {
  ToolParams tool;
  ForceLaw cutting;
  StructureParams structure;
  WorkpieceParams workpiece;
  double dt = 1.0e-3;        // s, process step (the largest, when substeps are automatic)
  int substeps = 1;          // process steps per update() cycle; the cycle is dt * substeps
  // Automatic substeps: when > 0 (rad), each cycle is cut into as many steps (at least `substeps`,
  // at most `max_substeps`) as keep the spindle turn per step at or below this angle.
  double max_angle_per_step = 0.0;
  int max_substeps = 64;
  Scheme scheme = Scheme::arc;
  // A tooth's entry into and exit from the material are timed within the step, and its force
  // acts on the structure from then (simulation.contact = "resolved"); false: from the step's end.
  bool resolve_contact = true;
  // The spindle turns clockwise seen from +z (M3 on a usual machine) instead of counter-clockwise
  // (the paper's tool). The simulator then works in the frame mirrored at y = 0, where the same
  // cut turns counter-clockwise: up- and down-milling come out right with the unchanged core.
  bool clockwise = false;
  double tolerance = 1.0e-9; // m, lengths below this count as zero (docs/paper-notes.md item 2)

  // Throws ConfigError naming the first offending key (scenario-file names, e.g. "tool.radius").
  void validate() const;
  double cycle_time() const noexcept { return dt * substeps; }
  // Slices (tool.slices) or layers of a layered workpiece: each holds a whole workpiece.
  int material_layers() const noexcept {
    return workpiece.layered ? static_cast<int>(workpiece.layers.size()) - 1 : tool.slices;
  }
  // Memory of the workpiece's material over all slices (bytes), as the simulator will hold it.
  double material_bytes() const noexcept;
  // The general workpiece's dexel lines (both families) and one grid's memory (bytes) at the
  // intervals set; 0 for the single field.
  double grid_lines() const noexcept;
  double grid_bytes() const noexcept;
  // Most process steps a cycle can have.
  int steps_per_cycle_limit() const noexcept { return max_angle_per_step > 0.0 ? max_substeps : substeps; }
};

// Automatic substeps for runs whose spindle speed comes from outside the scenario (the FMU, the C
// API and HAL component, and the replay of their runs). Where the scenario leaves them off
// (simulation.max_angle_per_step_deg = 0), they are turned on at the smallest tooth pitch (at most
// 90 deg, the key's range), so that no process step passes a tooth whatever speed the CNC or the
// importer commands: a step that turns by more than a pitch hands a tooth's chip to the next one,
// and the mean torque of a slot comes out 1.8-1.9 times the power balance's (10 teeth, 6600 and
// 12000 rpm at 1 ms; up to 0.99 pitch it is within 0.1 %). A cycle the scenario's own setting
// keeps within a pitch runs exactly as before; above simulation.max_substeps the step still
// turns too far and flag::step_exceeds_pitch says so (the adapters warn with the speed).
void substep_within_pitch(Model& m);
// A hash of every parameter of the model (FNV-1a over their values in a fixed order): a saved
// state carries its model's, and a simulator refuses a state of another model (another k_t or
// radius as much as another number of teeth).
std::uint64_t model_hash(const Model& m) noexcept;
// The highest spindle speed (rev/min) whose process steps stay within the smallest tooth pitch,
// with the substeps the model allows.
double max_rpm_within_pitch(const Model& m);

}  // namespace dexelmill
