#include "dexelmill/keys.hpp"

#include <array>
#include <cmath>
#include "text.hpp"
#include <stdexcept>

#include "dexelmill/error.hpp"
#include "dexelmill/tool.hpp"

namespace dexelmill {

namespace {

using K = KeyKind;

// The one table. Ranges are the reader's and the model's; where a key has a further condition
// (workpiece.x[1] > x[0], runout within a tenth of the radius, ...), the meaning says so and the
// reader or Model::validate checks it besides.
// Designated initializers name only the fields a key sets; the others keep their defaults.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
constexpr Key kKeys[] = {
    // tool
    {.table = "tool", .name = "radius", .unit = "m", .value = 0.01, .lo = 1e-6, .hi = 1.0,
     .meaning = "tool radius (the cutting edges' circle)", .fmu = true},
    {.table = "tool", .name = "teeth", .kind = K::integer, .value = 1, .lo = 1, .hi = kMaxTeeth,
     .meaning = "number of teeth N", .fmu = true},
    {.table = "tool", .name = "start_angle_deg", .unit = "deg", .lo = -360, .hi = 360,
     .meaning = "angle of tooth 0 at t = 0 (from +x, counter-clockwise)", .fmu = true, .degrees = true},
    {.table = "tool", .name = "pitch_deg", .kind = K::per_tooth, .unit = "deg", .shown_default = "uniform",
     .lo = 1e-3, .hi = 360, .hi_open = true,
     .meaning = "N angles from tooth j to tooth j+1, adding up to 360", .degrees = true},
    {.table = "tool", .name = "helix_deg", .unit = "deg", .lo = 0, .hi = 80, .hi_open = true,
     .meaning = "helix angle; a point at height z lags the tip by z tan(helix) / r", .fmu = true, .degrees = true},
    {.table = "tool", .name = "slices", .kind = K::integer, .lo = 0, .hi = kMaxSlices,
     .meaning = "axial slices over the depth of cut (layered workpiece: layers over the deepest cut); 0: "
                "automatic (a slice's lag at most the turn per step; 1 without helix; at most 128)",
     .fmu = true},
    {.table = "tool", .name = "runout", .kind = K::per_tooth, .unit = "m", .lo = -1e-3, .hi = 1e-3,
     .meaning = "N radial offsets of the teeth (+ outwards), each also within a tenth of the radius"},
    {.table = "tool", .name = "runout_offset", .unit = "m", .lo = 0, .hi = 1e-3,
     .meaning = "an eccentric spindle axis: its offset (also within a tenth of the radius)", .fmu = true},
    {.table = "tool", .name = "corner_radius", .unit = "m", .lo = 0, .hi = 1.0,
     .meaning = "the bottom's corner radius: 0 a flat end mill, = radius a ball nose, between a bull nose "
                "(solid block only: workpiece.z)",
     .fmu = true},
    {.table = "tool", .name = "runout_angle_deg", .unit = "deg", .lo = -360, .hi = 360,
     .meaning = "the eccentric axis' angle from tooth 0", .fmu = true, .degrees = true},
    // cutting
    {.table = "cutting", .name = "kt", .unit = "N/m^2", .value = 1e8, .lo = 0, .hi = 1e11,
     .meaning = "tangential cutting coefficient (Kienzle: k_c1.1)", .fmu = true},
    {.table = "cutting", .name = "kr", .unit = "N/m^2", .value = 0.6e8, .lo = 0, .hi = 1e11,
     .meaning = "radial cutting coefficient (Kienzle: k_c1.1)", .fmu = true},
    {.table = "cutting", .name = "kte", .unit = "N/m", .lo = 0, .hi = 1e7,
     .meaning = "tangential edge coefficient", .fmu = true},
    {.table = "cutting", .name = "kre", .unit = "N/m", .lo = 0, .hi = 1e7,
     .meaning = "radial edge coefficient", .fmu = true},
    {.table = "cutting", .name = "mt", .lo = 0, .hi = 1, .hi_open = true,
     .meaning = "Kienzle's tangential exponent: F = k a h_ref (h / h_ref)^(1 - m), h_ref = 1 mm; 0: linear law",
     .fmu = true},
    {.table = "cutting", .name = "mr", .lo = 0, .hi = 1, .hi_open = true,
     .meaning = "Kienzle's radial exponent", .fmu = true},
    {.table = "cutting", .name = "ka", .unit = "N/m^2", .lo = -1e11, .hi = 1e11,
     .meaning = "axial coefficient: F_z = k_a a h along +z (output fz; the structure is planar)", .fmu = true},
    {.table = "cutting", .name = "kt_end", .unit = "N/m^2", .shown_default = "cutting.kt", .lo = 0, .hi = 1e11,
     .meaning = "end edges (solid block: plunge, ramp): tangential coefficient, F_t = k_t,end h_a dr over the "
                "axial chip h_a; 0: cutting.kt",
     .fmu = true},
    {.table = "cutting", .name = "kr_end", .unit = "N/m^2", .shown_default = "cutting.kr", .lo = 0, .hi = 1e11,
     .meaning = "end edges: thrust normal to the floor, pushing the tool up (output fz), F_n = k_r,end h_a dr; "
                "0: cutting.kr",
     .fmu = true},
    {.table = "cutting", .name = "depth", .unit = "m", .value = 0.01, .lo = 0, .hi = 1,
     .meaning = "axial depth of cut", .fmu = true},
    // spindle
    {.table = "spindle", .name = "rpm", .unit = "rev/min", .value = 2000, .lo = 0, .hi = 1e5,
     .meaning = "spindle speed", .fmu = true},
    {.table = "spindle", .name = "direction", .kind = K::choice, .shown_default = "ccw", .choices = "ccw|cw",
     .meaning = "\"ccw\" (the paper's tool) or \"cw\" (M3 on a usual machine); a G-code programme sets it "
                "from M3/M4; unset, the HAL component takes it from LinuxCNC's spindle speed",
     .fmu = true},
    // path
    {.table = "path", .name = "start", .kind = K::pair, .unit = "m", .value = -0.01, .value2 = 0, .lo = -1e3,
     .hi = 1e3, .meaning = "tool centre at t = 0", .fmu = true},
    {.table = "path", .name = "feed", .unit = "m/s", .value = 0.01, .lo = -10, .hi = 10,
     .meaning = "feed speed of the straight path", .fmu = true},
    {.table = "path", .name = "direction_deg", .unit = "deg", .lo = -360, .hi = 360,
     .meaning = "feed direction from +x, taken modulo 360", .fmu = true, .degrees = true},
    {.table = "path", .name = "gcode", .kind = K::text,
     .meaning = "a G-code file (relative to the scenario file) run instead of the straight path; "
                "`run --gcode FILE` sets it"},
    {.table = "path", .name = "tool_table", .kind = K::text,
     .meaning = "a LinuxCNC tool table (lengths in the machine's units) for the programme's T words and cutter "
                "compensation; unset, T1-T1000 are all the scenario's tool (relative to the scenario file)"},
    {.table = "path", .name = "subroutine_path", .kind = K::text,
     .meaning = "directories (':'-separated, relative to the scenario file) searched for called subroutines after "
                "the programme's own directory, as LinuxCNC's [RS274NGC]SUBROUTINE_PATH"},
    {.table = "path", .name = "feed_override", .value = 1, .lo = 0.01, .hi = 10,
     .meaning = "factor on every programmed feed (path.feed, [[path.segment]] feeds, a G-code programme's F; not its "
                "rapids or dwells), as a CNC's feed override"},
    {.table = "path", .name = "spindle_override", .value = 1, .lo = 0.01, .hi = 10,
     .meaning = "factor on every programmed spindle speed (spindle.rpm, [[path.segment]] rpm, a programme's S), as a "
                "CNC's spindle override"},
    {.table = "path", .name = "segment", .kind = K::tables,
     .meaning = "`[[path.segment]]` tables, one per move, from path.start on (keys below)"},
    {.table = "path.segment", .name = "to", .optional = true, .kind = K::pair, .unit = "m", .lo = -1e3, .hi = 1e3,
     .meaning = "end point [x, y] of the move"},
    {.table = "path.segment", .name = "arc_center", .optional = true, .kind = K::pair, .unit = "m", .lo = -1e3, .hi = 1e3,
     .meaning = "an arc (G2/G3): its centre [x, y]; an end off the start's circle by up to 72 um or 0.1 % of the "
                "radius (LinuxCNC's tolerance) is reached on a spiral, as LinuxCNC does"},
    {.table = "path.segment", .name = "turn", .optional = true, .kind = K::choice, .choices = "ccw|cw",
     .meaning = "the arc's sense"},
    {.table = "path.segment", .name = "feed", .unit = "m/s", .shown_default = "path.feed", .lo = 1e-6, .hi = 10,
     .meaning = "feed speed of the move, along the tool's path in space (a ramp's or a plunge's too, as G1 F)"},
    {.table = "path.segment", .name = "rpm", .unit = "rev/min", .shown_default = "spindle.rpm", .lo = 0,
     .hi = 1e5, .meaning = "spindle speed of the move"},
    {.table = "path.segment", .name = "depth", .unit = "m", .shown_default = "cutting.depth", .lo = 0, .hi = 1,
     .meaning = "depth of cut of the move (a new depth starts at its start)"},
    {.table = "path.segment", .name = "depth_to", .optional = true, .unit = "m", .lo = 0, .hi = 1,
     .meaning = "a ramp from the move's depth (default: where the previous move ended) to this one at its end"},
    {.table = "path.segment", .name = "z", .optional = true, .unit = "m", .lo = -100, .hi = 100,
     .meaning = "the tool tip's height instead of depth (depth = workpiece.z[1] - z, or -z without workpiece.z)"},
    {.table = "path.segment", .name = "z_to", .optional = true, .unit = "m", .lo = -100, .hi = 100,
     .meaning = "the tip's height at the end instead of depth_to"},
    // workpiece
    {.table = "workpiece", .name = "model", .kind = K::choice, .shown_default = "auto",
     .choices = "auto|single|general",
     .meaning = "\"single\": the paper's field (one interval per dexel, cut from the -x face, straight cuts "
                "along x); \"general\": any path and outline; \"auto\": single for a straight +x path into the "
                "rectangle, general otherwise and wherever the caller commands the path (the HAL component, "
                "dexelmill replay, the FMU, Python's Simulator and Process, run with inputs off one line along x)",
     .fmu = true},
    {.table = "workpiece", .name = "x", .kind = K::pair, .unit = "m", .value = 0, .value2 = 0.2, .lo = -100,
     .hi = 100, .meaning = "the rectangle's x extent (x[1] > x[0]); single: dexels run along x", .fmu = true},
    {.table = "workpiece", .name = "y", .kind = K::pair, .unit = "m", .value = -0.05, .value2 = 0.05, .lo = -100,
     .hi = 100, .meaning = "the rectangle's y extent (y[1] > y[0])", .fmu = true},
    {.table = "workpiece", .name = "outline", .kind = K::polygon, .unit = "m", .lo = -100, .hi = 100,
     .meaning = "general: a simple polygon [[x, y], ...] instead of x, y; self-intersecting or degenerate "
                "outlines are refused"},
    {.table = "workpiece", .name = "holes", .kind = K::polygon, .unit = "m", .lo = -100, .hi = 100,
     .meaning = "general: polygons [[[x, y], ...], ...] strictly inside the outline and apart from each "
                "other (a pre-drilled hole)"},
    {.table = "workpiece", .name = "spacing", .unit = "m", .shown_default = "tool.radius / 50", .lo = 1e-6,
     .hi = 0.1, .meaning = "general: distance between the dexel lines of each family (at most 2 GB of lines)",
     .fmu = true},
    {.table = "workpiece", .name = "intervals", .kind = K::integer, .value = 8, .lo = 1, .hi = 64,
     .meaning = "general: material intervals per line (288 B each, fixed at set-up); with a programme, raised at "
                "set-up to the most pieces its moves leave on a line + 2 (refused beyond 64)",
     .fmu = true},
    {.table = "workpiece", .name = "dexels", .kind = K::integer, .value = 200, .lo = 1, .hi = 1 << 24,
     .meaning = "single: initial dexels, evenly spread in y (at most workpiece.capacity)", .fmu = true},
    {.table = "workpiece", .name = "capacity", .kind = K::integer, .value = 65536, .lo = 1, .hi = 1 << 24,
     .meaning = "single: most dexels the field may hold (152 B each, fixed at set-up)", .fmu = true},
    {.table = "workpiece", .name = "z", .optional = true, .kind = K::pair, .unit = "m", .lo = -100, .hi = 100,
     .meaning = "[bottom, top]: a 2.5D workpiece in layers (general), the tool tip at top - depth; layer "
                "boundaries at every depth of the programme, layers over the deepest cut at most (deepest "
                "cut) / tool.slices thick"},
    // structure
    {.table = "structure", .name = "model", .kind = K::choice, .shown_default = "rigid",
     .choices = "rigid|sdof-x|modal", .meaning = "the machine structure the tool sits on", .fmu = true},
    {.table = "structure", .name = "omega0", .unit = "rad/s", .value = 500, .lo = 1e-6, .hi = 1e6,
     .meaning = "sdof-x: natural angular frequency", .fmu = true},
    {.table = "structure", .name = "damping", .value = 0.1, .lo = 0, .hi = 5,
     .meaning = "sdof-x: damping ratio (see damping_reference)", .fmu = true},
    {.table = "structure", .name = "stiffness", .unit = "N/m", .value = 1e7, .lo = 1e-6, .hi = 1e12,
     .meaning = "sdof-x: stiffness", .fmu = true},
    {.table = "structure", .name = "damping_reference", .kind = K::choice, .shown_default = "absolute",
     .choices = "absolute|relative",
     .meaning = "\"absolute\" (the paper: the damper acts on the tool's position) or \"relative\" (on its "
                "deflection)",
     .fmu = true},
    {.table = "structure", .name = "integrator", .kind = K::choice, .shown_default = "exact",
     .choices = "exact|double-shot", .meaning = "\"exact\" or the paper's \"double-shot\" (Eq. 19)", .fmu = true},
    {.table = "structure", .name = "force_hold", .kind = K::choice, .shown_default = "first-order",
     .choices = "first-order|zero-order",
     .meaning = "the force between steps (double-shot: zero-order only, and its default)", .fmu = true},
    {.table = "structure", .name = "modes", .kind = K::tables,
     .meaning = "modal: `[[structure.modes]]` tables, 1 to 16 (keys below)"},
    {.table = "structure.modes", .name = "direction", .kind = K::choice, .shown_default = "x", .choices = "x|y",
     .meaning = "the mode's direction"},
    {.table = "structure.modes", .name = "frequency_hz", .unit = "Hz", .value = 100, .lo = 1e-6, .hi = 1e5,
     .meaning = "natural frequency"},
    {.table = "structure.modes", .name = "damping", .value = 0.05, .lo = 0, .hi = 5, .meaning = "damping ratio"},
    {.table = "structure.modes", .name = "stiffness", .unit = "N/m", .value = 1e7, .lo = 1e-6, .hi = 1e12,
     .meaning = "modal stiffness"},
    // simulation
    {.table = "simulation", .name = "dt", .unit = "s", .value = 1e-3, .lo = 1e-7, .hi = 0.1,
     .meaning = "process step", .fmu = true},
    {.table = "simulation", .name = "duration", .unit = "s", .value = 0.5, .lo = 1e-7, .hi = 1e4,
     .meaning = "length of the run (a programme: at most its length)", .fmu = true},
    {.table = "simulation", .name = "substeps", .kind = K::integer, .value = 1, .lo = 1, .hi = 10000,
     .meaning = "process steps per update() cycle", .fmu = true},
    {.table = "simulation", .name = "max_angle_per_step_deg", .unit = "deg", .lo = 0, .hi = 90,
     .meaning = "> 0: choose the substeps of each cycle to keep the spindle turn per step below this; 0: off",
     .fmu = true, .degrees = true},
    {.table = "simulation", .name = "max_substeps", .kind = K::integer, .value = 64, .lo = 1, .hi = 1000,
     .meaning = "most substeps a cycle may take (automatic substeps; at least simulation.substeps)", .fmu = true},
    {.table = "simulation", .name = "scheme", .kind = K::choice, .shown_default = "arc",
     .choices = "arc|instant|paper",
     .meaning = "chip scheme: \"arc\" (the edge on its true arc), \"instant\" or \"paper\" (single only)",
     .fmu = true},
    {.table = "simulation", .name = "contact", .kind = K::choice, .shown_default = "resolved",
     .choices = "resolved|step",
     .meaning = "\"resolved\": a tooth's entry into and exit from the material are timed within the step and its "
                "force acts on the structure from then (exact integrator); \"step\": from the step's end",
     .fmu = true},
    {.table = "simulation", .name = "tolerance", .unit = "m", .value = 1e-9, .lo = 1e-15, .hi = 1e-5,
     .meaning = "lengths below this count as zero", .fmu = true},
    // machine
    {.table = "machine", .name = "origin", .kind = K::pair, .unit = "m", .value = 0, .value2 = 0, .lo = -100,
     .hi = 100, .meaning = "machine XY of the scenario's (0, 0) (CNC adapters)", .fmu = true},
    {.table = "machine", .name = "top_z", .unit = "m", .lo = -100, .hi = 100,
     .meaning = "machine Z of the workpiece top: depth = top_z - z (CNC adapters, the FMU's u_z)", .fmu = true},
    {.table = "machine", .name = "units", .kind = K::choice, .shown_default = "mm", .choices = "mm|m|inch",
     .meaning = "the machine's length unit (HAL component; G-code takes its units from G20/G21)", .fmu = true},
    {.table = "machine", .name = "rapid_speed", .unit = "m/s", .value = 0.1, .lo = 1e-3, .hi = 10,
     .meaning = "G0 moves of an offline G-code run", .fmu = true},
    {.table = "machine", .name = "spindle_rpm", .optional = true, .kind = K::pair, .unit = "rev/min", .lo = 1,
     .hi = 1e5, .meaning = "the spindle's speed range [min, max] (min < max) in which the chatter control "
                          "looks for a stable speed; not given: the control never moves the spindle"},
    // control
    {.table = "control", .name = "avoidance", .kind = K::choice, .shown_default = "on", .choices = "on|off",
     .meaning = "\"on\": a rising chatter flag moves the spindle to a stable speed; \"off\": never (the adaptive feed still runs)"},
    {.table = "control", .name = "margin", .value = 0.2, .lo = 0, .hi = 10, .lo_open = true,
     .meaning = "a stable speed's critical depth is at least the present depth times (1 + margin)"},
    {.table = "control", .name = "force_limit", .optional = true, .unit = "N", .lo = 0, .hi = 1e7, .lo_open = true,
     .meaning = "resultant cutting force (its mean over a tooth pitch, a revolution for a variable pitch or runout) the adaptive feed holds; not given: no adaptive feed"},
    {.table = "control", .name = "kp", .value = 0.5, .lo = 0, .hi = 100,
     .meaning = "adaptive feed: proportional gain of the PI that trims its feed-forward (factor per relative force error)"},
    {.table = "control", .name = "ki", .unit = "1/s", .value = 5.0, .lo = 0, .hi = 1e4,
     .meaning = "adaptive feed: integral gain"},
    {.table = "control", .name = "min_feed", .value = 0.05, .lo = 0.01, .hi = 1,
     .meaning = "adaptive feed: smallest feed scale (the feed never stops in the cut)"},
    {.table = "control", .name = "spindle_rate", .unit = "rev/min/s", .value = 2000, .lo = 0, .hi = 1e7,
     .lo_open = true, .meaning = "run --control: how fast the spindle follows a new speed (the HIL's is LinuxCNC's)"},
    {.table = "control", .name = "speeds", .kind = K::integer, .value = 201, .lo = 3, .hi = 2001,
     .meaning = "entries of the stability table (sdm at set-up) over machine.spindle_rpm"},
};
#pragma GCC diagnostic pop

constexpr std::string_view kTables[] = {"tool", "cutting", "spindle", "path", "workpiece",
                                         "structure", "simulation", "machine", "control"};

std::string number_text(double v) { return text::format("{:g}", v); }

}  // namespace

bool Key::in_range(double v) const noexcept {
  if (!std::isfinite(v)) return false;
  if (lo_open ? !(v > lo) : !(v >= lo)) return false;
  if (hi_open ? !(v < hi) : !(v <= hi)) return false;
  return true;
}

bool Key::allows(std::string_view word) const noexcept { return choice_index(word) >= 0; }

int Key::choice_index(std::string_view word) const noexcept {
  std::string_view rest = choices;
  for (int i = 0; !rest.empty(); ++i) {
    const auto bar = rest.find('|');
    if (rest.substr(0, bar) == word) return i;
    rest = bar == std::string_view::npos ? std::string_view() : rest.substr(bar + 1);
  }
  return -1;
}

int Key::choice_count() const noexcept {
  if (choices.empty()) return 0;
  int n = 1;
  for (char c : choices) n += c == '|' ? 1 : 0;
  return n;
}

std::string Key::range_text() const {
  switch (kind) {
    case K::choice: {
      std::string s = "\"";
      for (char c : choices) {
        if (c == '|') {
          s.append("\", \"");
        } else {
          s += c;
        }
      }
      s += '"';
      return s;
    }
    case K::text:
    case K::tables:
      return "";
    default: break;
  }
  const auto bound = [&](double v) { return kind == K::integer ? text::format("{}", static_cast<long long>(v)) : number_text(v); };
  std::string s = text::format("{}{}, {}{}", lo_open ? "(" : "[", bound(lo), bound(hi), hi_open ? ")" : "]");
  if (!unit.empty()) {
    s += ' ';
    s.append(unit);
  }
  return s;
}

std::string Key::default_text() const {
  if (optional || kind == K::text || kind == K::tables || kind == K::polygon) return "";
  if (kind == K::choice) return text::format("\"{}\"", shown_default);
  if (!shown_default.empty()) return std::string(shown_default);
  if (kind == K::pair) return text::format("[{}, {}]", number_text(value), number_text(value2));
  return number_text(value);
}

std::span<const Key> keys() noexcept { return kKeys; }
std::span<const std::string_view> key_tables() noexcept { return kTables; }

const Key* find_key(std::string_view dotted) noexcept {
  for (const Key& k : kKeys) {
    if (dotted.size() == k.table.size() + 1 + k.name.size() && dotted.substr(0, k.table.size()) == k.table &&
        dotted[k.table.size()] == '.' && dotted.substr(k.table.size() + 1) == k.name) {
      return &k;
    }
  }
  return nullptr;
}

const Key& key(std::string_view dotted) {
  const Key* k = find_key(dotted);
  if (k == nullptr) throw std::logic_error(text::format("no scenario key {} in the key table", dotted));
  return *k;
}

void check_key(const Key& k, double v, std::string_view shown, std::string_view extra) {
  if (k.in_range(v)) return;
  const std::string name = shown.empty() ? k.dotted() : std::string(shown);
  throw ConfigError(text::format("{} = {} is out of range: allowed {}{}", name, v, k.range_text(), extra));
}

std::string keys_markdown() {
  std::string out = "| key | default | allowed | meaning |\n|---|---|---|---|\n";
  for (const Key& k : kKeys) {
    std::string meaning(k.meaning);
    out += text::format("| `{}` | {} | {} | {} |\n", k.dotted(), k.default_text(), k.range_text(), meaning);
  }
  return out;
}

}  // namespace dexelmill
