// The key table (keys.hpp) drives the reader, Model::validate and docs/keys.md: every numeric key is
// refused just outside the table's range by the reader with the table's words, Model::validate
// refuses what the reader refuses, the built-in defaults are the table's, and docs/keys.md's table
// is the generated one.
#include <gtest/gtest.h>

#include <cmath>
#include <fmt/format.h>
#include <limits>
#include <set>
#include <fstream>
#include <sstream>
#include <string>

#include "dexelmill/keys.hpp"
#include "dexelmill/config/scenario.hpp"
#include "../src/text.hpp"
#include "dexelmill/analysis/output.hpp"
#include "dexelmill/output_fields.hpp"

using namespace dexelmill;

namespace {

// The text between a page's markers <!-- NAME:begin (generated: COMMAND) --> and <!-- NAME:end -->
// (a failure, and "", where they are missing).
std::string generated_section(const std::string& page, const std::string& name, const std::string& command) {
  std::ifstream in(std::string(DEXELMILL_SOURCE_DIR) + "/" + page);
  std::stringstream buf;
  buf << in.rdbuf();
  const std::string doc = buf.str();
  const std::string begin = "<!-- " + name + ":begin (generated: " + command + ") -->\n";
  const auto b = doc.find(begin);
  const auto e = doc.find("<!-- " + name + ":end -->");
  if (b == std::string::npos || e == std::string::npos || e < b) {
    ADD_FAILURE() << page << " lacks " << begin << " or its end marker";
    return "";
  }
  return doc.substr(b + begin.size(), e - b - begin.size());
}

std::string error_of(const std::string& toml, const std::vector<std::string>& overrides = {}) {
  try {
    parse_scenario(toml, "keys.toml", overrides);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

// A TOML value just outside the bound: the bound itself when that end is open, else a step beyond it
// (a relative 1e-3, at least 1e-3 of the range's scale, so that it is not lost in printing).
double outside(const Key& k, bool low) {
  const double b = low ? k.lo : k.hi;
  if (low ? k.lo_open : k.hi_open) return b;
  const double step = k.kind == KeyKind::integer ? 1.0 : std::max(std::abs(b) * 1e-3, 1e-18);
  return low ? b - step : b + step;
}

// The scenario text that puts value v into key k (arrays and tables as they must be written).
std::string toml_with(const Key& k, const std::string& v) {
  if (k.table == "path.segment") {
    const std::string to = k.name == "to" ? v : "[0.0, 0.0]";
    std::string s = fmt::format("[[path.segment]]\nto = {}\n", to);
    if (k.name == "arc_center") s += fmt::format("arc_center = {}\nturn = \"ccw\"\n", v);
    else if (k.name != "to") s += fmt::format("{} = {}\n", k.name, v);
    return s;
  }
  if (k.table == "structure.modes") {
    return fmt::format("[structure]\nmodel = \"modal\"\n[[structure.modes]]\n{} = {}\n", k.name, v);
  }
  return fmt::format("[{}]\n{} = {}\n", k.table, k.name, v);
}

std::string value_text(const Key& k, double v) {
  const std::string x = k.kind == KeyKind::integer ? fmt::format("{}", static_cast<long long>(v)) : fmt::format("{:.17g}", v);
  const std::string one = k.kind == KeyKind::integer ? x : (x.find_first_of(".e") == std::string::npos ? x + ".0" : x);
  if (k.kind == KeyKind::pair) return fmt::format("[{}, {}]", one, one);
  if (k.kind == KeyKind::per_tooth) return fmt::format("[{}]", one);  // the default tool has one tooth
  return one;
}

bool numeric(const Key& k) {
  return k.kind == KeyKind::number || k.kind == KeyKind::integer || k.kind == KeyKind::pair ||
         k.kind == KeyKind::per_tooth;
}

}  // namespace

TEST(Keys, EveryNumericKeyIsRefusedJustOutsideTheTablesRangeNamingItAndTheRange) {
  int checked = 0;
  for (const Key& k : keys()) {
    if (!numeric(k)) continue;
    for (bool low : {true, false}) {
      const double v = outside(k, low);
      const std::string msg = error_of(toml_with(k, value_text(k, v)));
      // The message names the key as written in the file (a table of an array carries its index).
      const std::string shown = k.table == "path.segment"    ? fmt::format("path.segment[0].{}", k.name)
                                : k.table == "structure.modes" ? fmt::format("structure.modes[0].{}", k.name)
                                                               : k.dotted();
      EXPECT_NE(msg.find(shown), std::string::npos) << k.dotted() << " = " << v << ": " << msg;
      EXPECT_NE(msg.find("out of range: allowed " + k.range_text()), std::string::npos)
          << k.dotted() << " = " << v << ": " << msg;
      ++checked;
    }
  }
  EXPECT_GE(checked, 2 * 50);  // every numeric key of the table, both ends
}

TEST(Keys, EveryDefaultLiesInItsRangeAndGivesTheEmptyScenario) {
  for (const Key& k : keys()) {
    if ((k.kind == KeyKind::number || k.kind == KeyKind::integer) && k.shown_default.empty() && !k.optional) {
      EXPECT_TRUE(k.in_range(k.value)) << k.dotted();
    }
    if (k.kind == KeyKind::pair && !k.optional && k.table != "path.segment") {
      EXPECT_TRUE(k.in_range(k.value) && k.in_range(k.value2)) << k.dotted();
    }
  }
  // Each top-level key written out at its default reads as the empty file does.
  const Scenario empty = parse_scenario("", "empty.toml");
  for (const Key& k : keys()) {
    if (k.table.find('.') != std::string_view::npos || k.optional || !k.shown_default.empty()) continue;
    if (k.kind != KeyKind::number && k.kind != KeyKind::integer) continue;
    const Scenario sc = parse_scenario(toml_with(k, value_text(k, k.value)), "default.toml");
    EXPECT_EQ(sc.model.tool.radius, empty.model.tool.radius) << k.dotted();
    EXPECT_EQ(sc.model.dt, empty.model.dt) << k.dotted();
    EXPECT_EQ(sc.depth, empty.depth) << k.dotted();
    EXPECT_EQ(sc.duration, empty.duration) << k.dotted();
  }
}

// The C++ defaults (Scenario{}, the built-in Table 1) are the table's defaults.
TEST(Keys, TheBuiltInScenarioHasTheTablesDefaults) {
  const Scenario b = table1_scenario();
  const Scenario f = parse_scenario("", "empty.toml");
  const Model& m = b.model;
  EXPECT_EQ(m.tool.radius, key("tool.radius").value);
  EXPECT_EQ(m.tool.teeth, key("tool.teeth").value);
  EXPECT_EQ(m.cutting.kt, key("cutting.kt").value);
  EXPECT_EQ(m.cutting.kr, key("cutting.kr").value);
  EXPECT_EQ(b.depth, key("cutting.depth").value);
  EXPECT_EQ(b.rpm, key("spindle.rpm").value);
  EXPECT_EQ(b.feed, key("path.feed").value);
  EXPECT_EQ(b.start.x, key("path.start").value);
  EXPECT_EQ(b.start.y, key("path.start").value2);
  EXPECT_EQ(m.workpiece.x_begin, key("workpiece.x").value);
  EXPECT_EQ(m.workpiece.x_end, key("workpiece.x").value2);
  EXPECT_EQ(m.workpiece.y_begin, key("workpiece.y").value);
  EXPECT_EQ(m.workpiece.y_end, key("workpiece.y").value2);
  EXPECT_EQ(m.workpiece.initial_dexels, key("workpiece.dexels").value);
  EXPECT_EQ(static_cast<double>(m.workpiece.capacity), key("workpiece.capacity").value);
  EXPECT_EQ(m.workpiece.intervals, key("workpiece.intervals").value);
  EXPECT_EQ(m.structure.omega0, key("structure.omega0").value);
  EXPECT_EQ(m.structure.damping, key("structure.damping").value);
  EXPECT_EQ(m.structure.stiffness, key("structure.stiffness").value);
  EXPECT_EQ(m.dt, key("simulation.dt").value);
  EXPECT_EQ(b.duration, key("simulation.duration").value);
  EXPECT_EQ(m.substeps, key("simulation.substeps").value);
  EXPECT_EQ(m.max_substeps, key("simulation.max_substeps").value);
  EXPECT_EQ(m.tolerance, key("simulation.tolerance").value);
  EXPECT_EQ(b.machine.rapid_speed, key("machine.rapid_speed").value);
  // and the file reader gives the same scenario
  EXPECT_EQ(f.model.tool.radius, m.tool.radius);
  EXPECT_EQ(f.model.structure.kind, m.structure.kind);
  EXPECT_EQ(f.model.scheme, m.scheme);
  EXPECT_EQ(f.model.workpiece.general, m.workpiece.general);
}

// What the reader refuses, Model::validate refuses too (a model built in C++, the Python module or
// the FMU does not pass the reader): the example, tool.radius = 5e-7 m, and the other keys
// whose ranges once differed.
TEST(Keys, ModelValidateRefusesWhatTheReaderRefuses) {
  const auto refused = [](auto change, const char* name) {
    Model m = table1_scenario().model;
    change(m);
    try {
      m.validate();
    } catch (const ConfigError& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find(name), std::string::npos) << msg;
      return;
    }
    ADD_FAILURE() << name << ": accepted by Model::validate";
  };
  refused([](Model& m) { m.tool.radius = 5e-7; }, "tool.radius = 5e-07 is out of range: allowed [1e-06, 1] m");
  refused([](Model& m) { m.structure.kind = StructureKind::sdof_x; m.structure.omega0 = 5e-7; }, "structure.omega0");
  refused([](Model& m) { m.structure.kind = StructureKind::sdof_x; m.structure.stiffness = 5e-7; }, "structure.stiffness");
  refused([](Model& m) { m.tool.teeth = 2; m.tool.pitch[1] = 1e-4 * kPi / 180.0; }, "tool.pitch_deg[0]");
  refused([](Model& m) { m.tool.runout_offset = 2e-3; m.tool.radius = 0.5; }, "tool.runout_offset = 0.002");
  refused([](Model& m) { m.cutting.mt = 1.0; }, "cutting.mt = 1 is out of range: allowed [0, 1)");
  refused([](Model& m) { m.tool.helix = 80.0 * kPi / 180.0; }, "tool.helix_deg");
  refused([](Model& m) { m.max_angle_per_step = -0.1; }, "simulation.max_angle_per_step_deg");
}

TEST(Keys, TheDocumentedTableIsTheGeneratedOne) {
  EXPECT_EQ(generated_section("docs/keys.md", "keys", "dexelmill keys --format markdown"), keys_markdown())
      << "docs/keys.md's key table is not the generated one: run\n  scripts/update_readme_tables.sh";
}

// The core's messages are formatted without fmt (src/text.hpp, the core links only Eigen): each
// placeholder they use must print as fmt prints it (the independent reference here), so that a
// message reads the same whichever builds it. Exact string equality: no tolerance.
TEST(Text, FormatsAsFmtDoes) {
  const double values[] = {0.0, -0.0, 1.0, 10.0, 100.0, 0.1, 0.3, 1e-4, 9.99e-5, 1e-5, 2.5e-7, 123456.789,
                           1e15, 1e16, 1.5e16, 12345678901234567.0, -3.25, 6.02214076e23, 1.0 / 3.0,
                           2e8, 7.0e8, 0.0003048, 5026.548245743669, std::numeric_limits<double>::infinity(),
                           std::numeric_limits<double>::min(), std::numeric_limits<double>::max()};
  for (double v : values) {
    EXPECT_EQ(dexelmill::text::format("{}", v), fmt::format("{}", v)) << v;
    EXPECT_EQ(dexelmill::text::format("{:g}", v), fmt::format("{:g}", v)) << v;
    EXPECT_EQ(dexelmill::text::format("{:.4g}", v), fmt::format("{:.4g}", v)) << v;
    EXPECT_EQ(dexelmill::text::format("{:.3g}", v), fmt::format("{:.3g}", v)) << v;
    if (std::abs(v) < 1e20) {
      EXPECT_EQ(dexelmill::text::format("{:.0f}", v), fmt::format("{:.0f}", v)) << v;
    }
  }
  for (long long i : {0LL, -7LL, 64LL, 1234567890123LL}) EXPECT_EQ(dexelmill::text::format("{}", i), fmt::format("{}", i));
  const std::string key = "tool.radius";
  EXPECT_EQ(dexelmill::text::format("{} = {} is out of range: allowed {}{}, {}] {}", key, 0.5, "(", 0, 1e-3, "m"),
            fmt::format("{} = {} is out of range: allowed {}{}, {}] {}", key, 0.5, "(", 0, 1e-3, "m"));
  EXPECT_EQ(dexelmill::text::format("{}{}", std::string_view("a"), 3u), "a3");
}

// The output fields (dexelmill/output_fields.hpp) are written once; every interface's names,
// units and words come from there. These tests fail when a copy drifts from the table.
TEST(Outputs, TheHalComponentDeclaresItsPinsFromTheFieldTable) {
  std::ifstream in(std::string(DEXELMILL_SOURCE_DIR) + "/adapters/linuxcnc/dexelmill.comp");
  std::stringstream buf;
  buf << in.rdbuf();
  const std::string comp = buf.str();
  std::istringstream generated(dexelmill::analysis::hal_pin_declarations());
  int pins = 0;
  for (std::string line; std::getline(generated, line); ++pins) {
    EXPECT_NE(comp.find(line + "\n"), std::string::npos)
        << "adapters/linuxcnc/dexelmill.comp lacks the generated declaration\n  " << line
        << "\n(dexelmill outputs --format hal prints them all)";
  }
  EXPECT_EQ(pins, 18);  // the fields with a pin: 7 of the simulator's, 11 of the process loop's
}

TEST(Outputs, TheDocumentedTableIsTheGeneratedOne) {
  EXPECT_EQ(generated_section("docs/outputs.md", "outputs", "dexelmill outputs --format markdown"),
            dexelmill::analysis::outputs_markdown())
      << "docs/outputs.md's field table is not the generated one: run\n  scripts/update_readme_tables.sh";
}

TEST(Outputs, CsvColumnsAreNameAndUnit) {
  // The rule that names timeseries.csv's columns, on the units the table uses.
  EXPECT_EQ(csv_column(find_field("t")), "t_s");
  EXPECT_EQ(csv_column(find_field("torque")), "torque_nm");
  EXPECT_EQ(csv_column(find_field("chatter_growth")), "chatter_growth_per_s");
  EXPECT_EQ(csv_column(find_field("stable_rpm")), "stable_rpm_rev_per_min");
  EXPECT_EQ(csv_column(find_field("chatter")), "chatter");
  EXPECT_EQ(find_field("no_such_field").name, nullptr);
  EXPECT_EQ(stat_key(find_field("torque"), "mean"), "torque_mean_nm");  // summary.json's keys
  EXPECT_EQ(stat_key(find_field("fx"), "min"), "fx_min_n");
  // Every field's name is unique across both tables, and every unit is SI or empty.
  std::set<std::string> names;
  for (const OutputField& f : kOutputFields) EXPECT_TRUE(names.insert(f.name).second) << f.name;
  for (const ProcessField& f : kProcessFields) EXPECT_TRUE(names.insert(f.name).second) << f.name;
  for (const char* n : kFmuOutputs) EXPECT_NE(find_field(n).name, nullptr) << n;
}
