// What a cycle reports: the Result of Simulator::update and the flag bits of Output::flags, each
// with its name and meaning in one table. The tables are the one place these facts are written:
// summary.json's flag names, the CLI's warnings, the FMU's `result` and `flags` descriptions and
// the C API's documentation come from them.
#pragma once

// dexelmill is C++20 (std::numbers, std::span, designated initializers): say so at once to a build
// that uses an older standard (an FMU importer's default).
#if __cplusplus < 202002L
#error "dexelmill needs C++20: compile with -std=c++20 (g++ 12 or later, clang 14 or later)"
#endif

#include <cstdint>
#include <span>

namespace dexelmill {

enum class Result {
  ok = 0,
  capacity_reached = 1,  // a dexel could not be inserted: the field is full; the run goes on
  invalid_input = 2,     // non-finite or out-of-range input: nothing advanced, last output held
  // The tool went where the model cannot follow (see flag::path_not_representable and
  // flag::spindle_stopped_in_material): from then on nothing is cut and the cutting force is zero
  // until reset(); the tool and structure still follow the command. Every later cycle returns it.
  halted = 3,
};

namespace flag {
inline constexpr std::uint32_t capacity_reached = 1u << 0;  // an insertion was refused this cycle
inline constexpr std::uint32_t invalid_input = 1u << 1;     // this cycle's input was refused
inline constexpr std::uint32_t step_exceeds_pitch = 1u << 2;  // a step turned the spindle by more
                                                              // than the smallest tooth pitch
inline constexpr std::uint32_t substeps_limited = 1u << 3;  // automatic substeps hit max_substeps
// The present material model has one interval per dexel, cut from the -x side: it can follow a
// tool that, at a depth of cut, moves along +x only while it is over the workpiece, and that
// starts cutting in front of the material (not inside it, not past it). Anything else sets this
// flag and halts the cutting (Result::halted). Sticky until reset().
inline constexpr std::uint32_t path_not_representable = 1u << 4;
// The spindle stands (rpm = 0) while the tool, at a depth of cut, is in material: a real tool
// would break; nothing is removed and no cutting force computed. Halts like the flag above.
inline constexpr std::uint32_t spindle_stopped_in_material = 1u << 5;
// The general workpiece (DexelGrid): a cut would split a line's material into more pieces than
// workpiece.intervals holds. The material would be wrong from then on: halts like the flags above.
inline constexpr std::uint32_t intervals_exhausted = 1u << 6;
// Set by Process (the CNC adapters' loop), not by Simulator: the machine's spindle turned the
// other way than the run's direction (the first one it turned in, or the scenario's
// spindle.direction). From then on nothing is cut.
inline constexpr std::uint32_t spindle_reversed = 1u << 7;
// The general workpiece: the commanded feed per tooth (the smallest pitch) exceeds
// kMaxFeedPerToothOfRadius of the tool radius over the workpiece at a depth of cut. Its removal
// (the blade sweeping each chord between the tip's crossings) is validated to 0.2 R (the torque
// balance within 0.1 %); at 0.3 R it is 25 % off. Halts.
inline constexpr std::uint32_t feed_per_tooth_too_large = 1u << 8;
// Flags that halt the cutting.
inline constexpr std::uint32_t halting = path_not_representable | spindle_stopped_in_material |
                                         intervals_exhausted | feed_per_tooth_too_large;
// A process step turned by more than a tooth pitch: the force of that step is not reliable.
inline constexpr std::uint32_t unreliable_step = step_exceeds_pitch | substeps_limited;
}  // namespace flag

struct ResultText {
  Result result;
  const char* name;
  const char* meaning;
};
struct FlagText {
  std::uint32_t bit;
  const char* name;
  const char* meaning;
};

inline constexpr ResultText kResultTexts[] = {
    {Result::ok, "ok", "the cycle was simulated"},
    {Result::capacity_reached, "capacity_reached",
     "a dexel could not be inserted (the field is full); the run goes on with a coarser surface"},
    {Result::invalid_input, "invalid_input",
     "the input was non-finite or out of range: nothing advanced, the last output is held"},
    {Result::halted, "halted",
     "the tool went where the material model cannot follow (see the halting flags): nothing is cut "
     "from then on until reset; the tool and structure still follow the command"},
};

// Every flag of the simulator by its bit, its name in summary.json and what it tells the user.
inline constexpr FlagText kFlagTexts[] = {
    {flag::capacity_reached, "capacity_reached",
     "the dexel field was full: dexels that should have been inserted were not, the surface is "
     "coarser than the model's resolution (raise workpiece.capacity)"},
    {flag::invalid_input, "invalid_input",
     "some cycles' inputs were refused (non-finite or out of range); the last output was held"},
    {flag::step_exceeds_pitch, "step_exceeds_pitch",
     "a process step turned the spindle by more than the smallest tooth pitch: the forces are not "
     "reliable (lower simulation.dt or set simulation.max_angle_per_step_deg)"},
    {flag::substeps_limited, "substeps_limited",
     "automatic substeps hit simulation.max_substeps: some steps turned by more than "
     "simulation.max_angle_per_step_deg"},
    {flag::path_not_representable, "path_not_representable",
     "the tool moved over the workpiece in a way the material model cannot follow (with "
     "workpiece.model = \"single\": not along x; with a planar model: it started to cut inside the "
     "material, a plunge, or the depth of cut stepped up over it; with the solid block: the tool "
     "was placed inside it): cutting stopped there"},
    {flag::spindle_stopped_in_material, "spindle_stopped_in_material",
     "the spindle stood (rpm = 0) while the tool was in material at a depth of cut: nothing is "
     "cut and no cutting force computed from there on (a real tool would break)"},
    {flag::intervals_exhausted, "intervals_exhausted",
     "a cut would have split a dexel's material into more pieces than workpiece.intervals holds: "
     "cutting stopped there (raise workpiece.intervals, at most 64)"},
    {flag::spindle_reversed, "spindle_reversed",
     "the machine's spindle turned the other way than the run's direction (its first one, or "
     "spindle.direction): nothing is cut from then on (the material model holds one direction per run)"},
    {flag::feed_per_tooth_too_large, "feed_per_tooth_too_large",
     "the feed per tooth exceeded 20 % of the tool radius over the workpiece: the general "
     "workpiece follows cuts up to that (its removal is validated there); cutting stopped"},
};

constexpr std::span<const ResultText> result_texts() noexcept { return kResultTexts; }
constexpr std::span<const FlagText> flag_texts() noexcept { return kFlagTexts; }

// The Result's name ("ok", "halted", ...), "?" for a value outside the enum.
constexpr const char* to_string(Result result) noexcept {
  for (const ResultText& r : kResultTexts) {
    if (r.result == result) return r.name;
  }
  return "?";
}

}  // namespace dexelmill
