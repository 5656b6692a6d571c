// Scenario files: every key checked, errors that name the key, the value and the range.
#include <gtest/gtest.h>

#include <string>

#include "dexelmill/config/scenario.hpp"

using namespace dexelmill;

namespace {
// Expects parse_scenario to throw a ConfigError whose message contains every fragment.
void expect_error(const std::string& toml, std::initializer_list<const char*> fragments,
                  const std::vector<std::string>& overrides = {}) {
  try {
    parse_scenario(toml, "test.toml", overrides);
    FAIL() << "no error for:\n" << toml;
  } catch (const ConfigError& e) {
    const std::string msg = e.what();
    for (const char* f : fragments) EXPECT_NE(msg.find(f), std::string::npos) << msg << "\n lacks: " << f;
  }
}
}  // namespace

TEST(Scenario, ExamplesParseToThePapersTable1) {
  const Scenario sc = load_scenario(std::string(DEXELMILL_EXAMPLES) + "/table1.toml");
  EXPECT_EQ(sc.model.tool.radius, 0.01);
  EXPECT_EQ(sc.model.tool.teeth, 1);
  EXPECT_EQ(sc.model.cutting.kt, 1e8);
  EXPECT_EQ(sc.model.cutting.kr, 0.6e8);
  EXPECT_EQ(sc.depth, 0.01);
  EXPECT_EQ(sc.rpm, 2000.0);
  EXPECT_EQ(sc.feed, 0.01);
  EXPECT_EQ(sc.model.scheme, Scheme::arc);
  EXPECT_EQ(load_scenario(std::string(DEXELMILL_EXAMPLES) + "/table1_n2.toml").model.tool.teeth, 2);
  EXPECT_EQ(load_scenario(std::string(DEXELMILL_EXAMPLES) + "/table1_n4.toml").model.tool.teeth, 4);
}

TEST(Scenario, EmptyFileGivesTheDefaults) {
  const Scenario sc = parse_scenario("", "empty.toml");
  EXPECT_EQ(sc.model.workpiece.initial_dexels, 200);
  EXPECT_EQ(sc.model.dt, 1e-3);
  EXPECT_EQ(sc.cycles(), 500u);
}

TEST(Scenario, UnknownKeysAndTablesAreRefused) {
  expect_error("[tool]\nradiuss = 0.01\n", {"unknown key tool.radiuss", "radius", "teeth"});
  expect_error("[tools]\nradius = 0.01\n", {"unknown table [tools]", "tool"});
}

TEST(Scenario, WrongTypesAreRefused) {
  expect_error("[tool]\nradius = \"big\"\n", {"tool.radius must be a number", "string"});
  expect_error("[tool]\nteeth = 2.5\n", {"tool.teeth must be an integer"});
  expect_error("[path]\nstart = 0.0\n", {"path.start must be an array"});
  expect_error("[path]\nstart = [0.0]\n", {"path.start has 1 elements", "allowed 2"});
  expect_error("[simulation]\nscheme = 3\n", {"simulation.scheme must be a string"});
}

TEST(Scenario, OutOfRangeAndNonFiniteValuesNameTheRange) {
  expect_error("[tool]\nradius = -0.01\n", {"tool.radius = -0.01", "out of range", "[1e-06, 1] m"});
  expect_error("[tool]\nteeth = 33\n", {"tool.teeth = 33", "[1, 32]"});
  expect_error("[simulation]\ndt = nan\n", {"simulation.dt = nan", "out of range"});
  expect_error("[simulation]\ndt = inf\n", {"simulation.dt = inf"});
  expect_error("[spindle]\nrpm = -100\n", {"spindle.rpm = -100", "rev/min"});
  expect_error("[cutting]\ndepth = 2.0\n", {"cutting.depth = 2", "[0, 1] m"});
  expect_error("[simulation]\nscheme = \"fast\"\n", {"simulation.scheme = \"fast\"", "arc, instant, paper"});
  expect_error("[structure]\nmodel = \"elastic\"\n", {"structure.model", "rigid"});
}

TEST(Scenario, CrossFieldChecks) {
  expect_error("[workpiece]\ndexels = 300\ncapacity = 200\n", {"workpiece.dexels = 300", "capacity"});
  expect_error("[workpiece]\nx = [0.2, 0.1]\n", {"workpiece.x[1] = 0.1", "after x[0]"});
  // The fuzzer's workpiece (fuzz/corpus/scenario/degenerate_workpiece_width) and a tiny outline.
  expect_error("[workpiece]\nx = [0.0, 5e-109]\n", {"workpiece.x[1] = 5e-109", "at least 1e-06 m after x[0]"});
  expect_error("[workpiece]\noutline = [[0.0, 0.0], [1e-7, 0.0], [1e-7, 1e-7]]\n", {"workpiece.x[1] = 1e-07", "workpiece.outline's extent"});
  expect_error("[simulation]\ndt = 1e-3\nduration = 1e-4\n", {"simulation.duration", "shorter than one cycle"});
  // The fuzzer's programme on an 8 m outline at 1 um (8.15e6 lines): refused by the grid's size
  // before the programme's intervals are counted line by line (that ran past the fuzzer's 20 s).
  expect_error("[path]\nstart = [-0.015, 0.0]\nfeed = 0.01\n[[path.segment]]\nto = [0.0, 0.0]\ndepth = 0.002\n"
               "[[path.segment]]\nto = [0.04, 5.0]\n[workpiece]\n"
               "outline = [[0.0, -0.06], [0.06, -0.03], [0.06, 8.03], [0.0, 0.03]]\nspacing = 1.0e-6\n",
               {"workpiece.spacing = 1e-06 m gives 8150000 lines", "more than the 2 GB allowed"});
  expect_error("[tool]\nteeth = 3\npitch_deg = [100, 100, 100]\n", {"tool.pitch_deg adds up to 300"});
  expect_error("[tool]\nteeth = 3\npitch_deg = [180, 180]\n", {"tool.pitch_deg has 2 elements"});
}

TEST(Scenario, SyntaxErrorsGiveTheLine) {
  expect_error("[tool]\nradius = = 0.01\n", {"test.toml:2:"});
}

TEST(Scenario, OverridesAreAppliedBeforeChecking) {
  const Scenario sc = parse_scenario("[tool]\nteeth = 1\n", "t.toml",
                                     {"tool.teeth=4", "simulation.scheme=paper", "workpiece.y=[-0.02, 0.02]",
                                      "spindle.rpm=600"});
  EXPECT_EQ(sc.model.tool.teeth, 4);
  EXPECT_EQ(sc.model.scheme, Scheme::paper);
  EXPECT_EQ(sc.model.workpiece.y_begin, -0.02);
  EXPECT_EQ(sc.rpm, 600.0);
  expect_error("", {"tool.radius = 5"}, {"tool.radius=5"});
  expect_error("", {"--set teeth=4", "table.key=value"}, {"teeth=4"});
}

TEST(Scenario, VariablePitch) {
  const Scenario sc = parse_scenario("[tool]\nteeth = 3\npitch_deg = [100, 130, 130]\n", "t.toml");
  const Tool tool = Tool::compile(sc.model.tool);
  EXPECT_NEAR(tool.angle[1] * 180.0 / 3.14159265358979323846, 100.0, 1e-12);
  EXPECT_NEAR(tool.angle[2] * 180.0 / 3.14159265358979323846, 230.0, 1e-12);
  EXPECT_NEAR(tool.min_pitch * 180.0 / 3.14159265358979323846, 100.0, 1e-12);
}

TEST(Scenario, StructureKeys) {
  const Scenario t2 = load_scenario(std::string(DEXELMILL_EXAMPLES) + "/table2.toml");
  EXPECT_EQ(t2.model.structure.kind, StructureKind::sdof_x);
  EXPECT_EQ(t2.model.structure.omega0, 500.0);
  EXPECT_EQ(t2.model.structure.damping, 0.1);
  EXPECT_EQ(t2.model.structure.stiffness, 1e7);
  EXPECT_EQ(t2.model.structure.integrator, Integrator::exact);
  EXPECT_EQ(t2.model.structure.force_hold, ForceHold::first_order);
  const Scenario ds = parse_scenario("[structure]\nmodel = \"sdof-x\"\nintegrator = \"double-shot\"\n", "t.toml");
  EXPECT_EQ(ds.model.structure.force_hold, ForceHold::zero_order);  // Eq. (19) holds the force
  const Scenario modal = parse_scenario(
      "[structure]\nmodel = \"modal\"\nmodes = [ {direction = \"x\", frequency_hz = 800, damping = 0.03, "
      "stiffness = 2e7}, {direction = \"y\", frequency_hz = 900, damping = 0.04, stiffness = 3e7} ]\n",
      "t.toml");
  EXPECT_EQ(modal.model.structure.mode_count, 2);
  EXPECT_EQ(modal.model.structure.modes[1].direction, 1);
  EXPECT_EQ(modal.model.structure.modes[1].frequency_hz, 900.0);
}

TEST(Scenario, StructureErrors) {
  expect_error("[structure]\nmodel = \"sdof-x\"\nintegrator = \"double-shot\"\nomega0 = 20000\n[simulation]\ndt = 1e-3\n",
               {"double-shot\" is unstable", "structure.omega0 = 20000", "use structure.integrator = \"exact\""});
  expect_error("[structure]\nmodel = \"modal\"\n", {"needs structure.modes"});
  expect_error("[structure]\nmodel = \"modal\"\nmodes = [ {direction = \"z\"} ]\n",
               {"structure.modes[0].direction = \"z\"", "x, y"});
  expect_error("[structure]\nmodel = \"modal\"\nmodes = [ {frequency_hz = -5} ]\n",
               {"structure.modes[0].frequency_hz = -5"});
  expect_error("[structure]\nmodel = \"modal\"\nmodes = [ {freq = 5} ]\n", {"unknown key structure.modes[0].freq"});
  expect_error("[structure]\ndamping_reference = \"holder\"\n", {"structure.damping_reference", "absolute, relative"});
}

// Each word of a choice key (keys.cpp) reads as the value it names: the reader lists the values in
// the key table's order of the words (TableReader::pick), so this pins that order word by word.
TEST(Scenario, EveryChoiceWordReadsAsItsValue) {
  const auto sc = [](const std::string& over) { return parse_scenario("", "t.toml", {over}); };
  EXPECT_EQ(sc("structure.model=\"rigid\"").model.structure.kind, StructureKind::rigid);
  EXPECT_EQ(sc("structure.model=\"sdof-x\"").model.structure.kind, StructureKind::sdof_x);
  EXPECT_EQ(sc("structure.damping_reference=\"absolute\"").model.structure.damping_reference, DampingReference::absolute);
  EXPECT_EQ(sc("structure.damping_reference=\"relative\"").model.structure.damping_reference, DampingReference::relative);
  EXPECT_EQ(sc("structure.integrator=\"exact\"").model.structure.integrator, Integrator::exact);
  EXPECT_EQ(sc("structure.integrator=\"double-shot\"").model.structure.integrator, Integrator::double_shot);
  EXPECT_EQ(sc("structure.integrator=\"double-shot\"").model.structure.force_hold, ForceHold::zero_order);
  EXPECT_EQ(sc("structure.force_hold=\"first-order\"").model.structure.force_hold, ForceHold::first_order);
  EXPECT_EQ(sc("structure.force_hold=\"zero-order\"").model.structure.force_hold, ForceHold::zero_order);
  EXPECT_EQ(sc("simulation.scheme=\"arc\"").model.scheme, Scheme::arc);
  EXPECT_EQ(sc("simulation.scheme=\"instant\"").model.scheme, Scheme::instant);
  EXPECT_EQ(sc("simulation.scheme=\"paper\"").model.scheme, Scheme::paper);
  EXPECT_TRUE(sc("simulation.contact=\"resolved\"").model.resolve_contact);
  EXPECT_FALSE(sc("simulation.contact=\"step\"").model.resolve_contact);
  EXPECT_EQ(sc("machine.units=\"mm\"").machine.units_to_m, 1e-3);
  EXPECT_EQ(sc("machine.units=\"m\"").machine.units_to_m, 1.0);
  EXPECT_EQ(sc("machine.units=\"inch\"").machine.units_to_m, 0.0254);
  EXPECT_TRUE(sc("control.avoidance=\"on\"").control.avoidance);
  EXPECT_FALSE(sc("control.avoidance=\"off\"").control.avoidance);
  const Scenario modes = parse_scenario(
      "[structure]\nmodel = \"modal\"\nmodes = [{direction = \"x\", frequency_hz = 100.0, damping = 0.02, stiffness = 1e7},"
      " {direction = \"y\", frequency_hz = 120.0, damping = 0.02, stiffness = 1e7}]\n", "t.toml");
  EXPECT_EQ(modes.model.structure.kind, StructureKind::modal);
  EXPECT_EQ(modes.model.structure.modes[0].direction, 0);
  EXPECT_EQ(modes.model.structure.modes[1].direction, 1);
}

// One reader for every source: the same tables as values (a Python dict's, an FMU's) and as TOML
// text read to the same scenario (every model parameter: model_hash; and the run's own keys), with
// the same refusals naming the key; settings replace a file's keys (and the overrides').
TEST(Scenario, ValuesAndTomlTextAreReadByOneReader) {
  const std::string text = R"([tool]
radius = 0.006
teeth = 4
pitch_deg = [80, 100, 80, 100]
[cutting]
kt = 7.0e8
depth = 0.004
[structure]
model = "modal"
modes = [{direction = "x", frequency_hz = 800.0, damping = 0.03, stiffness = 2.0e7}]
[path]
start = [-0.01, 0.002]
[simulation]
contact = "step"
)";
  Value tables;
  tables.set("tool", "radius", Value::of(0.006));
  tables.set("tool", "teeth", Value::of(4LL));
  tables.set("tool", "pitch_deg", Value::array({Value::of(80LL), Value::of(100LL), Value::of(80LL), Value::of(100LL)}));
  tables.set("cutting", "kt", Value::of(7.0e8));
  tables.set("cutting", "depth", Value::of(0.004));
  tables.set("structure", "model", Value::of(std::string("modal")));
  Value mode;
  mode.fields = {{"direction", Value::of(std::string("x"))}, {"frequency_hz", Value::of(800.0)},
                 {"damping", Value::of(0.03)}, {"stiffness", Value::of(2.0e7)}};
  tables.set("structure", "modes", Value::array({mode}));
  tables.set("path", "start", Value::array({Value::of(-0.01), Value::of(0.002)}));
  tables.set("simulation", "contact", Value::of(std::string("step")));
  const Scenario from_text = parse_scenario(text, "t.toml");
  const Scenario from_values = read_scenario(tables, "values");
  EXPECT_EQ(model_hash(from_values.model), model_hash(from_text.model));
  EXPECT_EQ(from_values.depth, from_text.depth);
  EXPECT_EQ(from_values.start.y, from_text.start.y);
  EXPECT_EQ(from_values.model.structure.modes[0].frequency_hz, 800.0);
  // Replacing a key: set() keeps one value per key.
  tables.set("cutting", "depth", Value::of(0.006));
  EXPECT_EQ(read_scenario(tables, "values").depth, 0.006);
  // The same refusal, naming the key and the range.
  Value bad = tables;
  bad.set("tool", "radius", Value::of(-1.0));
  try {
    read_scenario(bad, "values");
    ADD_FAILURE() << "a negative radius was read";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("tool.radius = -1 is out of range"), std::string::npos) << e.what();
  }
  bad = tables;
  bad.set("tool", "teeth", Value::of(std::string("four")));
  try {
    read_scenario(bad, "values");
    ADD_FAILURE() << "a word was read as teeth";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("tool.teeth must be an integer"), std::string::npos) << e.what();
  }
  // A text with quotes and backslashes stays one text (no TOML text is written on the way): the
  // choice is refused naming the word as given.
  bad = tables;
  bad.set("structure", "model", Value::of(std::string("rigid\" x = \\\"1")));
  try {
    read_scenario(bad, "values");
    ADD_FAILURE() << "a bad choice was read";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("structure.model = \"rigid\" x = \\\"1\" is not allowed"), std::string::npos)
        << e.what();
  }
  // A file with settings in place of its keys, after the overrides.
  const std::string file = DEXELMILL_EXAMPLES + std::string("/table2.toml");
  Value settings;
  settings.set("cutting", "depth", Value::of(0.03));
  EXPECT_EQ(load_scenario(file, settings, {"cutting.depth=0.02"}).depth, 0.03);
  EXPECT_EQ(model_hash(load_scenario(file, settings).model), model_hash(load_scenario(file, {"cutting.depth=0.03"}).model));
}
