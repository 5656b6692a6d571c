// dexelmill for Python (pybind11): the same Scenario, Simulator::update, run and lobes the CLI
// uses, as a thin adapter. Built as dexelmill._core; python/dexelmill/__init__.py is the package.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "dexelmill/analysis/engagement_tables.hpp"
#include "dexelmill/analysis/lobes.hpp"
#include "dexelmill/analysis/run.hpp"
#include "dexelmill/chatter_monitor.hpp"
#include "dexelmill/control.hpp"
#include "dexelmill/output_fields.hpp"
#include "dexelmill/process.hpp"
#include "dexelmill/status.hpp"
#include "dexelmill/keys.hpp"
#include "dexelmill/config/scenario.hpp"
#include "dexelmill/simulator.hpp"

namespace py = pybind11;
using namespace dexelmill;

namespace {

// A cycle's Output as Python sees it: the fields of kOutputFields as attributes, the teeth's chips,
// the cycle's Result.
struct PyOutput {
  Output o;
  int teeth = 1;
  int result = 0;
};

// What the online detector and the control keep between cycles, for Python.
struct PyMonitor {
  ChatterMonitor monitor;
};
struct PyController {
  std::unique_ptr<Controller> control;
  std::string note;
};
// The process loop (process.hpp) and the last cycle it ran.
struct PyProcess {
  std::unique_ptr<Process> process;
  std::string note;
  int teeth = 1;
  // The tables of the engagements the controller asks for, computed in update() when it does
  // (Python is not a real-time loop: the cycle that asks waits for them, as `run --control` does).
  std::unique_ptr<analysis::EngagementTables> tables;
};
struct PyCycle {
  PyOutput output;
  ProcessOutput po;  // the monitor's reading and the controller's commands (kProcessFields)
};

// A Python value as a scenario's Value (config/scenario.hpp): bool, int, float, str, list or
// tuple, dict; anything else is refused naming where it stands.
Value value_of(const py::handle& h, const std::string& where) {
  if (py::isinstance<py::bool_>(h)) return Value::of(h.cast<bool>());
  if (py::isinstance<py::int_>(h)) return Value::of(h.cast<long long>());
  if (py::isinstance<py::float_>(h)) return Value::of(h.cast<double>());
  if (py::isinstance<py::str>(h)) return Value::of(h.cast<std::string>());
  if (py::isinstance<py::dict>(h)) {
    Value t;
    for (const auto& [k, v] : h.cast<py::dict>()) {
      if (!py::isinstance<py::str>(k)) throw ConfigError(where + ": a key must be a string, got " + std::string(py::repr(k)));
      const std::string key = k.cast<std::string>();
      t.fields.push_back({key, value_of(v, where.empty() ? key : where + "." + key)});
    }
    return t;
  }
  if (py::isinstance<py::list>(h) || py::isinstance<py::tuple>(h)) {
    std::vector<Value> items;
    std::size_t i = 0;
    for (const auto& e : h) items.push_back(value_of(e, where + "[" + std::to_string(i++) + "]"));
    return Value::array(std::move(items));
  }
  // numpy scalars and arrays: as the Python numbers and lists they hold.
  if (py::hasattr(h, "dtype") && py::hasattr(h, "tolist")) return value_of(h.attr("tolist")(), where);
  // other numbers: as a float when they convert to one.
  if (py::hasattr(h, "__float__")) return Value::of(py::float_(py::reinterpret_borrow<py::object>(h)).cast<double>());
  throw ConfigError(where + " = " + std::string(py::repr(h)) +
                    ": allowed numbers, strings, booleans, lists and dicts of them");
}

// A state as bytes and back (Simulator and Process have the same save/load contract).
template <class T>
py::bytes state_bytes_of(const T& object) {
  std::string buf(object.state_capacity(), '\0');
  buf.resize(object.save_state(buf.data(), buf.size()));
  return py::bytes(buf);
}
template <class T>
void restore_state_of(T& object, const py::bytes& b, const char* what) {
  const std::string s = b;
  if (object.load_state(s.data(), s.size()) != Result::ok) {
    throw py::value_error(std::string("restore: not a state of a ") + what + " of this model (or damaged); the " + what +
                          " was reset");
  }
}

// workpiece.model = "auto" where the caller commands the path (Simulator, Process, run with
// inputs): the general workpiece, which follows any path (follow_any_path, as the HAL component and
// the FMU). Given inputs that keep to one line along x at one depth, the scenario's choice stays.
Model commanded_model(const Scenario& sc, const std::vector<double>* inputs = nullptr) {
  if (inputs != nullptr) {
    bool along_x = true;
    for (std::size_t k = 4; k < inputs->size() && along_x; k += 4) {
      along_x = (*inputs)[k + 1] == (*inputs)[1] && (*inputs)[k + 3] == (*inputs)[3];
    }
    if (along_x) return sc.model;
  }
  Scenario c = sc;
  follow_any_path(c);
  return c.model;
}

// The whole run: one row per cycle (the scenario's inputs, or inputs[n] = (u_x, u_y, rpm, depth)).
py::dict run_arrays(const Scenario& sc, py::object inputs) {
  std::vector<double> in;
  std::size_t cycles = sc.cycles() + 1;
  if (!inputs.is_none()) {
    auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(inputs);
    if (!a || a.ndim() != 2 || a.shape(1) != 4) {
      throw py::value_error("inputs must be an array of shape (cycles, 4): u_x (m), u_y (m), spindle_rpm, depth (m)");
    }
    cycles = static_cast<std::size_t>(a.shape(0));
    in.assign(a.data(), a.data() + a.size());
  }
  const char* names[] = {"t", "u_x", "u_y", "x", "y", "fx", "fy", "fz", "torque", "chip_max", "flags", "chatter"};
  constexpr int kColumns = 12;
  std::vector<double> cols[kColumns];
  for (auto& c : cols) c.resize(cycles);
  std::uint32_t all_flags = 0;
  {
    py::gil_scoped_release release;
    // The process loop as `dexelmill run` runs it (the scenario's direction; speeds as magnitudes).
    const Model model = in.empty() ? sc.model : commanded_model(sc, &in);
    Process process(model, Process::Direction::fixed);
    const double direction = sc.model.clockwise ? -1.0 : 1.0;
    ProcessOutput po;
    const Output& o = po.sim;
    for (std::size_t n = 0; n < cycles; ++n) {
      const Input u = in.empty() ? sc.input_at(static_cast<double>(n) * sc.model.cycle_time())
                                 : Input{in[4 * n], in[4 * n + 1], in[4 * n + 2], in[4 * n + 3]};
      process.update({u.u_x, u.u_y, direction * u.spindle_rpm, u.depth}, po);
      const double row[kColumns] = {o.t, o.u_x, o.u_y, o.x, o.y, o.fx, o.fy, o.fz, o.torque, o.chip_max,
                                    static_cast<double>(o.flags), po.chatter.on ? 1.0 : 0.0};
      for (int k = 0; k < kColumns; ++k) cols[k][n] = row[k];
      all_flags |= o.flags;
    }
  }
  py::dict d;
  for (int k = 0; k < kColumns; ++k) d[names[k]] = py::array_t<double>(static_cast<py::ssize_t>(cycles), cols[k].data());
  d["all_flags"] = all_flags;
  return d;
}

}  // namespace

PYBIND11_MODULE(_core, m) {
  m.doc() = "dexelmill: milling forces and regenerative chatter in the time domain (dexel model)";
  py::register_exception<ConfigError>(m, "ConfigError", PyExc_ValueError);

  // The code's tables (status.hpp, output_fields.hpp): the package makes Result, Flag and
  // OUTPUT_FIELDS of them.
  m.def("result_table", [] {
    py::list l;
    for (const ResultText& r : result_texts()) l.append(py::make_tuple(static_cast<int>(r.result), r.name, r.meaning));
    return l;
  });
  m.def("flag_table", [] {
    py::list l;
    for (const FlagText& f : flag_texts()) l.append(py::make_tuple(f.bit, f.name, f.meaning));
    return l;
  });
  m.def("output_fields", [] {
    py::list l;
    for (const OutputField& f : kOutputFields) l.append(py::make_tuple(f.name, f.unit, f.meaning));
    return l;
  });
  m.def("process_fields", [] {
    py::list l;
    for (const ProcessField& f : kProcessFields) l.append(py::make_tuple(f.name, f.unit, f.meaning));
    return l;
  });

  auto output = py::class_<PyOutput>(m, "Output", "One cycle's Output: the fields of dexelmill.OUTPUT_FIELDS as "
                                                  "attributes (SI units), chip (m, one per tooth), result");
  for (const OutputField& f : kOutputFields) {
    const auto get = f.get;
    output.def_property_readonly(f.name, [get](const PyOutput& p) { return get(p.o); },
                                 (std::string(f.meaning) + (f.unit[0] != 0 ? std::string(" (") + f.unit + ")" : "")).c_str());
  }
  output.def_property_readonly("chip", [](const PyOutput& p) {
    return py::array_t<double>(static_cast<py::ssize_t>(p.teeth), p.o.chip.data());
  }, "chip thickness of each tooth in the last step, its largest over the slices (m)");
  output.def_property_readonly("result_code", [](const PyOutput& p) { return p.result; });
  output.def("__getitem__", [](const py::object& self, const std::string& name) -> py::object {
    if (!py::hasattr(self, name.c_str())) throw py::key_error(name);
    return py::getattr(self, name.c_str());
  }, "out[\"fx\"]: the attribute of that name (the dict access of earlier versions)");

  py::class_<PyMonitor>(m, "ChatterMonitor",
                        "The online chatter detector of the HAL component, fed one Output per cycle")
      .def(py::init([](const Simulator& sim) {
             auto p = std::make_unique<PyMonitor>();
             p->monitor.reset(sim.tool());
             return p;
           }),
           py::arg("simulator"))
      .def("observe", [](PyMonitor& p, const PyOutput& out, double rpm) { p.monitor.observe(out.o, std::abs(rpm)); },
           py::arg("output"), py::arg("spindle_rpm"))
      .def_property_readonly("chatter", [](const PyMonitor& p) { return p.monitor.chatter(); }, "the online flag")
      .def_property_readonly("frequency_rad_s", [](const PyMonitor& p) { return p.monitor.frequency_rad_s(); })
      .def_property_readonly("level_m", [](const PyMonitor& p) { return p.monitor.level_m(); })
      .def_property_readonly("growth_per_s", [](const PyMonitor& p) { return p.monitor.growth_per_s(); });

  py::class_<PyController>(m, "Controller",
                           "The chatter control: the nearest stable speed of the scenario's stability table "
                           "(machine.spindle_rpm, control.margin; sdm, computed here) and the adaptive feed "
                           "(control.force_limit)")
      .def(py::init([](const Scenario& sc, unsigned jobs) {
             auto p = std::make_unique<PyController>();
             StabilityTable table;
             {
               py::gil_scoped_release release;
               table = analysis::stability_table(sc, &p->note, jobs);
             }
             p->control = std::make_unique<Controller>(sc.control, std::move(table), Tool::compile(sc.model.tool));
             return p;
           }),
           py::arg("scenario"), py::arg("jobs") = 2)
      .def_property_readonly("note", [](const PyController& p) { return p.note; }, "what the set-up found")
      .def(
          "update",
          [](PyController& p, double t, double programmed_rpm, double rpm, double depth, double fx, double fy,
             bool chatter) {
            Controller::Out o;
            p.control->update({t, programmed_rpm, rpm, depth, fx, fy, chatter, {}}, o);
            py::dict d;
            d["critical_depth"] = o.critical_depth;
            d["stable_rpm"] = o.stable_rpm;
            d["no_stable_speed"] = o.no_stable_speed;
            d["spindle_override"] = o.spindle_override;
            d["feed_scale"] = o.feed_scale;
            d["force"] = o.force;
            d["speed_changes"] = o.speed_changes;
            return d;
          },
          py::arg("t"), py::arg("programmed_rpm"), py::arg("rpm"), py::arg("depth"), py::arg("fx"), py::arg("fy"),
          py::arg("chatter"),
          "One cycle: time (s), the programmed and present speeds (rev/min), depth (m), force (N), the online "
          "flag; returns the critical depth (m), the stable speed (rev/min), the override and feed scale.");

  auto cycle_class = py::class_<PyCycle>(m, "Cycle", "One cycle of the process loop: the simulator's Output, and the "
                                              "fields of dexelmill.PROCESS_FIELDS (the online monitor's reading, "
                                              "the controller's commands) as attributes")
      .def_property_readonly("output", [](const PyCycle& c) { return c.output; }, "the simulator's Output")
      .def_property_readonly("result_code", [](const PyCycle& c) { return c.output.result; });
  for (const ProcessField& f : kProcessFields) {
    const auto get = f.get;
    const FieldType type = f.type;
    cycle_class.def_property_readonly(f.name, [get, type](const PyCycle& c) -> py::object {
      const double v = get(c.po);
      if (type == FieldType::boolean) return py::bool_(v != 0.0);
      if (type != FieldType::real) return py::int_(static_cast<long long>(v));
      return py::float_(v);
    }, (std::string(f.meaning) + (f.unit[0] != 0 ? std::string(" (") + f.unit + ")" : "")).c_str());
  }

  py::class_<PyProcess>(m, "Process",
                        "The process loop every adapter runs (the HAL component, the FMU, `dexelmill run`): spindle "
                        "direction, simulator, online chatter monitor and, with control=True, the controller "
                        "(stable speed from the scenario's stability table, computed here by sdm; adaptive feed)")
      .def(py::init([](const Scenario& sc, bool control, const std::string& direction, unsigned jobs) {
             auto p = std::make_unique<PyProcess>();
             Process::Direction d = Process::Direction::fixed;
             if (direction == "machine") {
               d = Process::Direction::from_machine;
             } else if (direction != "scenario") {
               throw ConfigError("Process: direction = \"" + direction + "\" is not allowed: use \"scenario\" "
                                 "(the scenario's spindle.direction) or \"machine\" (the first turn decides)");
             }
             StabilityTable table;
             if (control) {
               py::gil_scoped_release release;
               table = analysis::stability_table(sc, &p->note, jobs);
             }
             const bool serve = control && !table.empty();
             p->process = std::make_unique<Process>(commanded_model(sc), d, control ? &sc.control : nullptr,
                                                    std::move(table));
             if (serve) p->tables = std::make_unique<analysis::EngagementTables>(sc.straight_cut(), sc.control, jobs);
             p->teeth = sc.model.tool.teeth;
             return p;
           }),
           py::arg("scenario"), py::arg("control") = false, py::arg("direction") = "scenario", py::arg("jobs") = 2)
      .def(
          "update",
          [](PyProcess& p, double u_x, double u_y, double rpm, double depth, double programmed_rpm,
             double programmed_feed) {
            ProcessOutput po;
            PyCycle c;
            c.output.result =
                static_cast<int>(p.process->update({u_x, u_y, rpm, depth, programmed_rpm, programmed_feed}, po));
            if (p.tables) {
              py::gil_scoped_release release;
              p.tables->serve(po, *p.process);
            }
            c.output.o = po.sim;
            c.output.teeth = p.teeth;
            c.po = po;
            return c;
          },
          py::arg("u_x"), py::arg("u_y"), py::arg("spindle_rpm"), py::arg("depth"), py::arg("programmed_rpm") = -1.0,
          py::arg("programmed_feed") = -1.0,
          "One cycle: commanded position (m), signed speed (rev/min, > 0 counter-clockwise seen from +z, < 0 "
          "clockwise: a clockwise scenario takes negative speeds), depth (m), the programme's speed without the "
          "override (rev/min; < 0: |spindle_rpm|), the programme's path speed at feed scale 1 (m/s, F along the "
          "move; the adaptive feed's reference; < 0: unknown, the feed scale put out is taken as applied). "
          "Returns a Cycle.")
      .def("reset", [](PyProcess& p) { p.process->reset(); })
      .def_property_readonly("direction", [](const PyProcess& p) { return p.process->direction(); },
                             "+1 counter-clockwise, -1 clockwise, 0 not decided yet")
      .def_property_readonly("note", [](const PyProcess& p) { return p.note; }, "what the controller's set-up found")
      .def("state", [](const PyProcess& p) { return state_bytes_of(*p.process); },
           "The loop's whole mutable state (simulator, monitor, controller, direction) as bytes.")
      .def("restore", [](PyProcess& p, const py::bytes& b) { restore_state_of(*p.process, b, "process"); },
           py::arg("state"));

  py::class_<Scenario>(m, "Scenario", "A scenario: the model and the run it describes (SI units)")
      .def_static(
          "load",
          [](const std::string& path, const std::vector<std::string>& overrides, const py::object& settings) {
            if (settings.is_none()) return load_scenario(path, overrides);
            if (!py::isinstance<py::dict>(settings)) throw ConfigError("settings must be a dict of tables");
            return load_scenario(path, value_of(settings, ""), overrides);
          },
          py::arg("path"), py::arg("overrides") = std::vector<std::string>{}, py::arg("settings") = py::none(),
          "Reads a scenario file (TOML); settings: a dict of tables whose keys replace the file's "
          "({\"cutting\": {\"depth\": 0.03}}), also the overrides' (\"table.key=value\" strings). Raises "
          "ConfigError naming the key.")
      .def_static(
          "from_toml",
          [](const std::string& text, const std::vector<std::string>& overrides) {
            return parse_scenario(text, "<python>", overrides);
          },
          py::arg("text"), py::arg("overrides") = std::vector<std::string>{}, "A scenario from TOML text.")
      .def_static(
          "from_dict",
          [](const py::dict& tables, const std::vector<std::string>& overrides, const py::object& settings) {
            if (settings.is_none()) return read_scenario(value_of(tables, ""), "<python dict>", overrides);
            if (!py::isinstance<py::dict>(settings)) throw ConfigError("settings must be a dict of tables");
            const Value s = value_of(settings, "");
            return read_scenario(value_of(tables, ""), "<python dict>", overrides, &s);
          },
          py::arg("tables"), py::arg("overrides") = std::vector<std::string>{}, py::arg("settings") = py::none(),
          "A scenario from a dict of tables ({\"tool\": {\"radius\": 0.01}, ...}; [[path.segment]] as a list of "
          "dicts), read as a scenario file with those tables is. Raises ConfigError naming the key.")
      .def_property_readonly("source", [](const Scenario& s) { return s.source; })
      .def_property_readonly("duration", [](const Scenario& s) { return s.duration; }, "s")
      .def_property_readonly("cycle_time", [](const Scenario& s) { return s.model.cycle_time(); }, "s")
      .def_property_readonly("cycles", [](const Scenario& s) { return s.cycles(); })
      .def_property_readonly("rpm", [](const Scenario& s) { return s.rpm; }, "rev/min")
      .def_property_readonly("depth", [](const Scenario& s) { return s.depth; }, "m")
      .def_property_readonly("teeth", [](const Scenario& s) { return s.model.tool.teeth; })
      .def_property_readonly("slices", [](const Scenario& s) { return s.model.tool.slices; })
      .def("inputs",
           [](const Scenario& s) {
             const std::size_t n = s.cycles() + 1;
             py::array_t<double> a({static_cast<py::ssize_t>(n), static_cast<py::ssize_t>(4)});
             double* d = a.mutable_data();
             for (std::size_t k = 0; k < n; ++k) {
               const Input in = s.input_at(static_cast<double>(k) * s.model.cycle_time());
               d[4 * k] = in.u_x;
               d[4 * k + 1] = in.u_y;
               d[4 * k + 2] = in.spindle_rpm;
               d[4 * k + 3] = in.depth;
             }
             return a;
           },
           "The commanded inputs of every cycle of the run, shape (cycles + 1, 4): u_x, u_y (m), spindle_rpm, depth (m).")
      .def("input_at",
           [](const Scenario& s, double t) {
             const Input in = s.input_at(t);
             return py::make_tuple(in.u_x, in.u_y, in.spindle_rpm, in.depth);
           },
           py::arg("t"), "The commanded (u_x m, u_y m, spindle_rpm, depth m) at time t (s).");

  py::class_<Simulator>(m, "Simulator",
                        "Simulator::update, one cycle per call; no allocation after construction. The caller "
                        "commands the path: workpiece.model = \"auto\" takes the general workpiece")
      .def(py::init([](const Scenario& s) { return new Simulator(commanded_model(s)); }), py::arg("scenario"))
      .def(
          "update",
          [](Simulator& sim, double u_x, double u_y, double rpm, double depth) {
            PyOutput p;
            p.result = static_cast<int>(sim.update({u_x, u_y, rpm, depth}, p.o));
            p.teeth = sim.tool().teeth;
            return p;
          },
          py::arg("u_x"), py::arg("u_y"), py::arg("spindle_rpm"), py::arg("depth"),
          "Advances one cycle to the commanded position (m), speed (rev/min) and depth (m); returns the cycle's "
          "Output (attributes, or out[\"fx\"] as before; out.result is a dexelmill.Result).")
      .def(
          "update_into",
          [](Simulator& sim, py::array_t<double, py::array::c_style> inputs, py::array_t<double, py::array::c_style> out) {
            if (inputs.ndim() != 2 || inputs.shape(1) != 4) {
              throw py::value_error("update_into: inputs must be a C-contiguous float64 array of shape (cycles, 4): "
                                    "u_x (m), u_y (m), spindle_rpm, depth (m)");
            }
            const auto fields = static_cast<py::ssize_t>(kOutputFields.size());
            if (out.ndim() != 2 || out.shape(0) != inputs.shape(0) || out.shape(1) != fields) {
              throw py::value_error("update_into: out must be a C-contiguous float64 array of shape (cycles, " +
                                    std::to_string(fields) + "), one column per dexelmill.OUTPUT_FIELDS");
            }
            const double* in = inputs.data();
            double* o = out.mutable_data();
            const auto n = static_cast<std::size_t>(inputs.shape(0));
            Result last = Result::ok;
            {
              py::gil_scoped_release release;  // no Python object is made: the cycles write into `out`
              Output cycle;
              for (std::size_t k = 0; k < n; ++k) {
                last = sim.update({in[4 * k], in[4 * k + 1], in[4 * k + 2], in[4 * k + 3]}, cycle);
                double* row = o + k * kOutputFields.size();
                for (std::size_t f = 0; f < kOutputFields.size(); ++f) row[f] = kOutputFields[f].get(cycle);
              }
            }
            return static_cast<int>(last);
          },
          py::arg("inputs"), py::arg("out"),
          "Runs len(inputs) cycles (rows u_x, u_y, spindle_rpm, depth) and writes each cycle's Output into the "
          "preallocated out[k, :] (columns: dexelmill.OUTPUT_FIELDS), with the GIL released and no allocation; "
          "returns the last cycle's Result code.")
      .def("reset", &Simulator::reset)
      .def("state", [](const Simulator& sim) { return state_bytes_of(sim); },
           "The whole mutable state as bytes (restore() takes it back; a checkpoint file can hold it).")
      .def("restore", [](Simulator& sim, const py::bytes& b) { restore_state_of(sim, b, "simulator"); },
          py::arg("state"))
      .def_property_readonly("state_bytes", &Simulator::state_bytes, "memory held, fixed at construction (bytes)");

  m.def("run", &run_arrays, py::arg("scenario"), py::arg("inputs") = py::none(),
        "Runs the whole scenario (or the given inputs, shape (cycles, 4): u_x, u_y, rpm, depth) with the GIL "
        "released; returns a dict of numpy arrays, one value per cycle: t, u_x, u_y, x, y, fx, fy, fz, torque, "
        "chip_max, flags.");
  m.def(
      "run_summary",
      [](const Scenario& sc, bool series) -> py::object {
        std::string text;
        analysis::RunResult r;
        {
          py::gil_scoped_release release;
          r = analysis::run(sc);
          text = analysis::to_json(r.summary, sc).dump();
        }
        if (!series) return py::str(text);
        // The time series of the run, one value per cycle (samples[0] is the placing call at t = 0).
        const char* names[] = {"t", "x", "y", "fx", "fy", "torque", "depth"};
        std::vector<double> cols[7];
        for (auto& c : cols) c.reserve(r.samples.size());
        for (const analysis::Sample& q : r.samples) {
          const double row[7] = {q.t, q.x, q.y, q.fx, q.fy, q.torque, q.depth};
          for (int k = 0; k < 7; ++k) cols[k].push_back(row[k]);
        }
        py::dict d;
        for (int k = 0; k < 7; ++k) d[names[k]] = py::array_t<double>(static_cast<py::ssize_t>(cols[k].size()), cols[k].data());
        return py::make_tuple(text, d);
      },
      py::arg("scenario"), py::arg("series") = false,
      "Runs the scenario as `dexelmill run` does (GIL released) and returns its summary.json as JSON text "
      "(series: and a dict of its time series t, x, y, fx, fy, torque, depth); dexelmill.summary() parses it.");
  m.def(
      "lobes",
      [](const Scenario& sc, const std::vector<double>& rpms, const std::string& method, unsigned jobs) {
        analysis::LobeOptions opt;
        opt.rpms = rpms;
        opt.jobs = jobs;
        const analysis::LobeMethod solver = analysis::parse_lobe_method(method, "lobes: method");
        std::vector<analysis::LobePoint> pts;
        {
          py::gil_scoped_release release;
          pts = analysis::lobes(sc, solver, opt);
        }
        std::vector<double> depth, freq;
        for (const auto& p : pts) {
          depth.push_back(p.critical_depth_m);
          freq.push_back(p.chatter_frequency_rad_s);
        }
        py::dict d;
        d["rpm"] = py::array_t<double>(static_cast<py::ssize_t>(rpms.size()), rpms.data());
        d["critical_depth"] = py::array_t<double>(static_cast<py::ssize_t>(depth.size()), depth.data());
        d["chatter_frequency"] = py::array_t<double>(static_cast<py::ssize_t>(freq.size()), freq.data());
        return d;
      },
      py::arg("scenario"), py::arg("rpms"), py::arg("method") = "sdm", py::arg("jobs") = 2,
      "Critical depth of cut (m) and chatter frequency (rad/s) at each spindle speed (rev/min).");
  m.def(
      "keys",
      [] {
        py::list out;
        for (const Key& k : dexelmill::keys()) {
          py::dict d;
          d["key"] = k.dotted();
          d["unit"] = std::string(k.unit);
          d["default"] = k.default_text();
          d["allowed"] = k.range_text();
          d["meaning"] = std::string(k.meaning);
          out.append(d);
        }
        return out;
      },
      "Every scenario key from the one key table: key, unit, default, allowed, meaning.");
}
