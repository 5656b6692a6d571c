#include "dexelmill/model.hpp"

#include "dexelmill/height_field.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <type_traits>
#include "text.hpp"

#include "dexelmill/dexel_grid.hpp"
#include "dexelmill/keys.hpp"

namespace dexelmill {

const char* to_string(Scheme scheme) noexcept {
  switch (scheme) {
    case Scheme::paper: return "paper";
    case Scheme::instant: return "instant";
    case Scheme::arc: return "arc";
  }
  return "?";
}

namespace {

// Checks lo <= value <= hi (open ends where asked) and that value is finite: a condition beyond
// the key table's range (one key against another).
void check(const char* key, double value, double lo, double hi, const char* unit,
           bool lo_open = false) {
  const bool ok = std::isfinite(value) && (lo_open ? value > lo : value >= lo) && value <= hi;
  if (!ok) {
    throw ConfigError(text::format("{} = {} is out of range: allowed {}{}, {}] {}", key, value,
                                  lo_open ? "(" : "[", lo, hi, unit));
  }
}

// The key table's range of `name` (keys.hpp); a key in degrees is held in radians.
void check(const char* name, double value, std::string_view shown = {}) {
  const Key& k = key(name);
  check_key(k, k.degrees ? value * 180.0 / kPi : value, shown);
}

void validate_structure(const StructureParams& s, double dt) {
  if (s.kind == StructureKind::rigid) return;
  if (s.integrator == Integrator::double_shot && s.force_hold == ForceHold::first_order) {
    throw ConfigError(
        "structure.force_hold = \"first-order\" needs structure.integrator = \"exact\": the "
        "double-shot scheme (Eq. 19) holds the force over the step");
  }
  auto check_stable = [&](const char* what, double omega, double zeta) {
    if (s.integrator != Integrator::double_shot) return;
    const double limit = double_shot_stability_limit(zeta);
    if (omega * dt > limit) {
      throw ConfigError(text::format(
          "structure.integrator = \"double-shot\" is unstable for {} = {:g} rad/s at "
          "simulation.dt = {:g} s: omega * dt = {:.4g}, stable only up to {:.4g} at damping {:g}; "
          "use structure.integrator = \"exact\" or simulation.dt <= {:.4g} s",
          what, omega, dt, omega * dt, limit, zeta, limit / omega));
    }
  };
  if (s.kind == StructureKind::sdof_x) {
    check("structure.omega0", s.omega0);
    check("structure.damping", s.damping);
    check("structure.stiffness", s.stiffness);
    check_stable("structure.omega0", s.omega0, s.damping);
    return;
  }
  if (s.mode_count < 1 || s.mode_count > kMaxModes) {
    throw ConfigError(text::format("structure.modes has {} modes: allowed 1 to {}", s.mode_count, kMaxModes));
  }
  for (int i = 0; i < s.mode_count; ++i) {
    const Mode& m = s.modes[i];
    const std::string k = text::format("structure.modes[{}]", i);
    check("structure.modes.frequency_hz", m.frequency_hz, k + ".frequency_hz");
    check("structure.modes.damping", m.damping, k + ".damping");
    check("structure.modes.stiffness", m.stiffness, k + ".stiffness");
    check_stable((k + ".frequency_hz * 2 pi").c_str(), 2.0 * kPi * m.frequency_hz, m.damping);
  }
}

}  // namespace

double Model::grid_lines() const noexcept {
  const WorkpieceParams& w = workpiece;
  if (!(w.general && w.spacing > 0.0)) return 0.0;
  return std::ceil((w.x_end - w.x_begin) / w.spacing) + std::ceil((w.y_end - w.y_begin) / w.spacing);
}

double Model::grid_bytes() const noexcept {
  return 2.0 * grid_lines() * workpiece.intervals * static_cast<double>(DexelGrid::bytes_per_interval());
}

double Model::material_bytes() const noexcept {
  const WorkpieceParams& w = workpiece;
  double per = 0.0;
  if (w.general && w.spacing > 0.0) {
    per = grid_bytes();
  } else {
    per = static_cast<double>(w.capacity) * static_cast<double>(DexelField::bytes_per_dexel());
  }
  double floor = 0.0;  // the solid block's height field: its cells and the initial ones
  if (w.general && w.layered && w.spacing > 0.0) {
    floor = 2.0 * std::ceil((w.x_end - w.x_begin) / w.spacing) * std::ceil((w.y_end - w.y_begin) / w.spacing) *
            static_cast<double>(sizeof(HeightField::Cell));
  }
  return per * std::max(1, material_layers()) + floor;
}

void Model::validate() const {
  check("tool.radius", tool.radius);
  check("tool.teeth", tool.teeth);
  check("tool.start_angle_deg", tool.start_angle);
  double sum = 0.0;
  for (int j = 1; j < tool.teeth; ++j) sum += tool.pitch[j];
  if (!tool.uniform_pitch()) {
    for (int j = 1; j < tool.teeth; ++j) {
      check("tool.pitch_deg", tool.pitch[j], text::format("tool.pitch_deg[{}]", j - 1));
    }
    if (sum >= 2.0 * kPi) {
      throw ConfigError(text::format(
          "tool.pitch_deg: the pitches from tooth 0 to tooth {} add up to {} deg; allowed: less "
          "than 360 deg (the last pitch closes the circle)",
          tool.teeth - 1, sum * 180.0 / kPi));
    }
  }
  check("tool.helix_deg", tool.helix);
  // Resolved: 0 (automatic) has been replaced by a count (resolve_slices).
  check("tool.slices", tool.slices, 1, kMaxSlices, "(resolved)");
  for (int j = 0; j < tool.teeth; ++j) {
    const std::string name = text::format("tool.runout[{}]", j);
    check("tool.runout", tool.runout[j], name);
    check(name.c_str(), tool.runout[j], -0.1 * tool.radius, 0.1 * tool.radius, "m (a tenth of tool.radius)");
  }
  check("tool.runout_offset", tool.runout_offset);
  check("tool.runout_offset", tool.runout_offset, 0.0, 0.1 * tool.radius, "m (a tenth of tool.radius)");
  check("tool.runout_angle_deg", tool.runout_angle);
  check("tool.corner_radius", tool.corner_radius);
  check("tool.corner_radius", tool.corner_radius, 0.0, tool.radius, "m (at most tool.radius: = radius is a ball nose)");
  if (tool.corner_radius > 0.0 && !workpiece.layered) {
    throw ConfigError(text::format(
        "tool.corner_radius = {} m: a ball- or bull-nose end mill cuts with its local radius along Z, which only "
        "the solid block follows: give workpiece.z = [bottom, top] (or tool.corner_radius = 0, a flat end mill)",
        tool.corner_radius));
  }
  const std::pair<const char*, double> law[] = {{"cutting.kt", cutting.kt}, {"cutting.kr", cutting.kr},
                                                {"cutting.kte", cutting.kte}, {"cutting.kre", cutting.kre},
                                                {"cutting.mt", cutting.mt}, {"cutting.mr", cutting.mr},
                                                {"cutting.ka", cutting.ka}, {"cutting.kt_end", cutting.kt_end},
                                                {"cutting.kr_end", cutting.kr_end}};
  for (const auto& [name, value] : law) check(name, value);

  check("workpiece.x", workpiece.x_begin, "workpiece.x[0]");
  check("workpiece.x", workpiece.x_end, "workpiece.x[1]");
  // The far side at least kMinWorkpieceExtent after the near one: a narrower workpiece holds no
  // dexel line worth the name, and its line indices (extent / spacing) lose all precision (a
  // fuzzed 5e-109 m). An outline's bounding box stands for x and y here.
  const auto after = [](const char* near) {
    return text::format("m (at least {:g} m after {}; workpiece.outline's extent where the outline is given)",
                        kMinWorkpieceExtent, near);
  };
  check("workpiece.x[1]", workpiece.x_end, workpiece.x_begin + kMinWorkpieceExtent, 100.0, after("x[0]").c_str());
  check("workpiece.y", workpiece.y_begin, "workpiece.y[0]");
  check("workpiece.y", workpiece.y_end, "workpiece.y[1]");
  check("workpiece.y[1]", workpiece.y_end, workpiece.y_begin + kMinWorkpieceExtent, 100.0, after("y[0]").c_str());
  check("workpiece.capacity", static_cast<double>(workpiece.capacity));
  check("workpiece.dexels", workpiece.initial_dexels);
  check("workpiece.dexels", workpiece.initial_dexels, 1.0,
        static_cast<double>(workpiece.capacity), "dexels (at most workpiece.capacity)");

  if (!workpiece.general) {
    if (workpiece.layered) {
      throw ConfigError("workpiece.z (a 2.5D workpiece in layers) needs the general workpiece (workpiece.model = \"general\" or \"auto\")");
    }
    if (tool.slices > 1 && material_bytes() > kMaxGridBytes) {
      throw ConfigError(text::format(
          "tool.slices = {} slices of workpiece.capacity = {} dexels take {:.3g} GB, more than the {:.3g} GB allowed; "
          "use fewer slices or a smaller workpiece.capacity",
          tool.slices, workpiece.capacity, material_bytes() * 1e-9, kMaxGridBytes * 1e-9));
    }
  }
  if (workpiece.layered) {
    check("workpiece.z", workpiece.z_bottom, "workpiece.z[0]");
    check("workpiece.z", workpiece.z_top, "workpiece.z[1]");
    check("workpiece.z[1]", workpiece.z_top, workpiece.z_bottom, 100.0, "m (above z[0])", true);
    const std::size_t n = workpiece.layers.size();
    if (n < 2 || n - 1 > static_cast<std::size_t>(kMaxSlices) || workpiece.layers.front() != workpiece.z_bottom ||
        workpiece.layers.back() != workpiece.z_top) {
      throw ConfigError(text::format("workpiece layers: {} boundaries; allowed 2 to {} from workpiece.z[0] to workpiece.z[1]",
                                    n, kMaxSlices + 1));
    }
    for (std::size_t i = 1; i < n; ++i) {
      if (!(workpiece.layers[i] > workpiece.layers[i - 1])) throw ConfigError("workpiece layers must ascend");
    }
  }
  if (workpiece.general) {
    if (!workpiece.outline.empty()) check_outline(workpiece.outline, "workpiece.outline");
    check("workpiece.spacing", workpiece.spacing);
    check("workpiece.intervals", workpiece.intervals);
    const double lines = grid_lines(), bytes = grid_bytes();
    if (bytes > kMaxGridBytes) {
      throw ConfigError(text::format(
          "workpiece.spacing = {:g} m gives {:.0f} lines of {} intervals over the {:g} x {:g} m "
          "workpiece: {:.3g} GB, more than the {:.3g} GB allowed; use a coarser spacing (at least "
          "{:.3g} m) or fewer workpiece.intervals",
          workpiece.spacing, lines, workpiece.intervals, workpiece.x_end - workpiece.x_begin,
          workpiece.y_end - workpiece.y_begin, bytes * 1e-9, kMaxGridBytes * 1e-9,
          workpiece.spacing * bytes / kMaxGridBytes));
    }
    if (material_bytes() > kMaxGridBytes) {
      throw ConfigError(text::format(
          "{} {} of the general workpiece at workpiece.spacing = {:g} m take {:.3g} GB, more than the {:.3g} GB "
          "allowed; use fewer tool.slices, a coarser workpiece.spacing or fewer workpiece.intervals",
          material_layers(), workpiece.layered ? "layers" : "slices", workpiece.spacing, material_bytes() * 1e-9,
          kMaxGridBytes * 1e-9));
    }
    if (scheme != Scheme::arc) {
      throw ConfigError(text::format(
          "simulation.scheme = \"{}\" is a scheme of the single-interval field (workpiece.model = "
          "\"single\", straight cuts along +x); the general workpiece cuts on the tooth's arc: "
          "simulation.scheme = \"arc\"",
          to_string(scheme)));
    }
  }

  check("simulation.dt", dt);
  validate_structure(structure, dt);
  check("simulation.substeps", substeps);
  check("simulation.max_angle_per_step_deg", max_angle_per_step);
  check("simulation.max_substeps", max_substeps);
  if (max_angle_per_step != 0.0) {
    check("simulation.max_substeps", max_substeps, substeps, 1000, "(at least simulation.substeps)");
  }
  check("simulation.tolerance", tolerance);
}

void substep_within_pitch(Model& m) {
  if (m.max_angle_per_step > 0.0) return;  // the scenario's own choice
  m.max_angle_per_step = std::min(Tool::compile(m.tool).min_pitch, 0.5 * kPi);
  m.max_substeps = std::max(m.max_substeps, m.substeps);
}

double max_rpm_within_pitch(const Model& m) {
  const int steps = m.steps_per_cycle_limit();
  return Tool::compile(m.tool).min_pitch * steps / m.cycle_time() * 60.0 / (2.0 * kPi);
}

namespace {
// FNV-1a over the bytes of values (never over a struct's bytes: padding is not a value).
struct Hasher {
  std::uint64_t h = 14695981039346656037ull;
  template <class T>
  void operator()(const T& v) noexcept {
    static_assert(std::is_arithmetic_v<T> || std::is_enum_v<T>);
    unsigned char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    for (unsigned char c : b) h = (h ^ c) * 1099511628211ull;
  }
  void operator()(const Vec2& v) noexcept {
    (*this)(v.x);
    (*this)(v.y);
  }
  template <class T>
  void operator()(const std::vector<T>& v) noexcept {
    (*this)(v.size());
    for (const T& x : v) (*this)(x);
  }
};
}  // namespace

std::uint64_t model_hash(const Model& m) noexcept {
  // Every parameter, by hand; the sizes below fail to compile when a struct gains a field, so that
  // it is added here too (the hash would otherwise let a state of a model differing in it load).
  static_assert(sizeof(ToolParams) == 576 && sizeof(ForceLaw) == 72 && sizeof(Mode) == 32 &&
                    sizeof(StructureParams) == 568 && sizeof(WorkpieceParams) == 160 && sizeof(Model) == 1424,
                "a model parameter was added or removed: hash it in model_hash, then update these sizes");
  Hasher h;
  const ToolParams& t = m.tool;
  h(t.radius);
  h(t.teeth);
  h(t.start_angle);
  for (double p : t.pitch) h(p);
  h(t.helix);
  h(t.slices);
  for (double r : t.runout) h(r);
  h(t.runout_offset);
  h(t.runout_angle);
  h(t.corner_radius);
  const ForceLaw& f = m.cutting;
  for (double v : {f.kt, f.kr, f.kte, f.kre, f.mt, f.mr, f.ka, f.kt_end, f.kr_end}) h(v);
  const StructureParams& s = m.structure;
  h(s.kind);
  h(s.omega0);
  h(s.damping);
  h(s.stiffness);
  h(s.damping_reference);
  h(s.mode_count);
  for (const Mode& mode : s.modes) {
    h(mode.direction);
    h(mode.frequency_hz);
    h(mode.damping);
    h(mode.stiffness);
  }
  h(s.integrator);
  h(s.force_hold);
  const WorkpieceParams& w = m.workpiece;
  for (double v : {w.x_begin, w.x_end, w.y_begin, w.y_end, w.spacing, w.z_bottom, w.z_top}) h(v);
  h(w.initial_dexels);
  h(w.capacity);
  h(w.general);
  h(w.intervals);
  h(w.layered);
  h(w.layers);
  h(w.outline.outer);
  h(w.outline.holes.size());
  for (const auto& hole : w.outline.holes) h(hole);
  h(m.dt);
  h(m.substeps);
  h(m.max_angle_per_step);
  h(m.max_substeps);
  h(m.scheme);
  h(m.resolve_contact);
  h(m.clockwise);
  h(m.tolerance);
  return h.h;
}

}  // namespace dexelmill
