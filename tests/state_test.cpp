// The simulator's state as one value (MuJoCo's mj_copyData): saved into and restored from
// preallocated memory, copied between simulators of the same model, checkpointed to a file. The
// continuation after a restore must be bit-identical: forces compared with ==.
#include <gtest/gtest.h>

#include "cli_util.hpp"

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <vector>

#include "dexelmill/validation/dynamic_validation.hpp"
#include "dexelmill/config/scenario.hpp"
#include "dexelmill/simulator.hpp"

using namespace dexelmill;

namespace {

struct Trace {
  std::vector<double> fx, fy, x;
};

// Cycles [from, to) of the scenario's inputs.
Trace run(Simulator& sim, const Scenario& sc, std::size_t from, std::size_t to) {
  Trace t;
  Output out;
  for (std::size_t n = from; n < to; ++n) {
    sim.update(sc.input_at(static_cast<double>(n) * sc.model.cycle_time()), out);
    t.fx.push_back(out.fx);
    t.fy.push_back(out.fy);
    t.x.push_back(out.x);
  }
  return t;
}

void expect_identical(const Trace& a, const Trace& b, const char* what) {
  ASSERT_EQ(a.fx.size(), b.fx.size());
  for (std::size_t i = 0; i < a.fx.size(); ++i) {
    ASSERT_EQ(a.fx[i], b.fx[i]) << what << " cycle " << i;
    ASSERT_EQ(a.fy[i], b.fy[i]) << what << " cycle " << i;
    ASSERT_EQ(a.x[i], b.x[i]) << what << " cycle " << i;
  }
}

// Saved mid-cut, run on, restored: the same continuation; forked into a second simulator: the same.
void check_restore(const Scenario& sc, const char* what) {
  Simulator sim(sc.model);
  const std::size_t mid = sc.cycles() / 2, end = sc.cycles();
  run(sim, sc, 0, mid);
  std::vector<std::uint8_t> buffer(sim.state_capacity());
  const std::size_t bytes = sim.save_state(buffer.data(), buffer.size());
  ASSERT_GT(bytes, 0u) << what;
  Simulator fork(sc.model);
  ASSERT_EQ(fork.copy_state_from(sim), Result::ok) << what;
  const Trace first = run(sim, sc, mid, end);
  ASSERT_EQ(sim.load_state(buffer.data(), bytes), Result::ok) << what;
  expect_identical(first, run(sim, sc, mid, end), what);
  expect_identical(first, run(fork, sc, mid, end), what);
  // A checkpoint file, read back into a new simulator of the same model.
  const std::string file = dexelmill::test::temp_dir("state.bin");  // this process's own
  std::ofstream(file, std::ios::binary).write(reinterpret_cast<const char*>(buffer.data()), static_cast<std::streamsize>(bytes));
  std::vector<std::uint8_t> back(bytes);
  std::ifstream(file, std::ios::binary).read(reinterpret_cast<char*>(back.data()), static_cast<std::streamsize>(bytes));
  Simulator fresh(sc.model);
  ASSERT_EQ(fresh.load_state(back.data(), back.size()), Result::ok) << what;
  expect_identical(first, run(fresh, sc, mid, end), what);
  std::filesystem::remove(file);
}

}  // namespace

// Table 2 at 30 mm: chatter amplifies any difference; the single field with adaptive insertion.
TEST(State, RestoredMidCutTheChatteringTable2CutContinuesBitIdentically) {
  Scenario sc = analysis::table2_scenario();
  sc.depth = 0.03;
  sc.duration = 2.0;
  check_restore(sc, "table2 single");
}

// The general workpiece, and the end mill on a layered block (helix slices, runout, Kienzle).
TEST(State, TheGeneralWorkpieceAndTheEndMillRestoreBitIdentically) {
  Scenario sc = analysis::table2_scenario();
  sc.depth = 0.02;
  sc.duration = 1.5;
  sc.model.workpiece.general = true;
  sc.model.workpiece.spacing = 2e-4;
  check_restore(sc, "table2 general");
  const Scenario mill = parse_scenario(R"(
[tool]
radius = 0.01
teeth = 3
helix_deg = 30
slices = 4
runout = [1.0e-5, 0.0, 0.0]
[cutting]
mt = 0.2
depth = 0.0
[structure]
model = "sdof-x"
[spindle]
rpm = 3000.0
[path]
start = [-0.015, 0.0]
feed = 0.01
[[path.segment]]
to = [0.04, 0.0]
depth = 0.002
depth_to = 0.004
[workpiece]
outline = [[0.0, -0.03], [0.06, -0.03], [0.06, 0.03], [0.0, 0.03]]
z = [-0.01, 0.0]
spacing = 5.0e-4
[simulation]
dt = 2.0e-4
)",
                                       "mill.toml");
  check_restore(mill, "end mill layered");
}

// A state of another model, a truncated or damaged one: refused, never a crash.
TEST(State, AForeignOrDamagedStateIsRefused) {
  Scenario sc = analysis::table2_scenario();
  sc.duration = 0.6;
  Simulator sim(sc.model);
  run(sim, sc, 0, sc.cycles());
  std::vector<std::uint8_t> buffer(sim.state_capacity());
  const std::size_t bytes = sim.save_state(buffer.data(), buffer.size());
  ASSERT_GT(bytes, 0u);
  EXPECT_EQ(sim.save_state(buffer.data(), 16), 0u);  // too small
  // Another model, in its layout (teeth) or only in its parameters (k_t and the radius, the state's
  // size the same; then each alone, and the structure's damping): refused, nothing changed.
  const auto refused = [&](void (*change)(Model&), const char* what) {
    Model other = sc.model;
    change(other);
    Simulator foreign(other);
    EXPECT_EQ(foreign.load_state(buffer.data(), bytes), Result::invalid_input) << what;
    EXPECT_EQ(foreign.copy_state_from(sim), Result::invalid_input) << what;
  };
  refused([](Model& m) { m.tool.teeth = 4; }, "teeth");
  refused([](Model& m) {
    m.cutting.kt = 2e8;
    m.tool.radius = 0.012;
  }, "k_t and radius");
  refused([](Model& m) { m.cutting.kt = 2e8; }, "k_t");
  refused([](Model& m) { m.tool.radius = 0.012; }, "radius");
  refused([](Model& m) { m.structure.damping = 0.11; }, "damping");
  {
    Model other = sc.model;
    other.cutting.kt = 2e8;
    other.tool.radius = 0.012;
    Simulator foreign(other);
    EXPECT_EQ(foreign.state_capacity(), sim.state_capacity());  // the same layout: only the hash tells
  }
  Simulator same(sc.model);
  EXPECT_EQ(same.load_state(buffer.data(), bytes - 1), Result::invalid_input);  // truncated: reset
  Output out;
  EXPECT_EQ(same.update(sc.input_at(0.0), out), Result::ok);
  EXPECT_EQ(out.t, 0.0);  // placed anew
  std::vector<std::uint8_t> damaged(buffer.begin(), buffer.begin() + static_cast<std::ptrdiff_t>(bytes));
  // A vector's size field beyond its capacity: the dexel field's count (the first 8-byte word after
  // the plain parts that holds the field's dexel count; the plain parts are doubles, flags and
  // counters, none of them equal to it by chance here, which the search checks by finding it once
  // after the slices' edges).
  const std::uint64_t count = sim.field().size();
  std::size_t at = 0;
  for (std::size_t k = sizeof(std::uint64_t); k + sizeof count <= bytes; k += sizeof count) {
    std::uint64_t v = 0;
    std::memcpy(&v, damaged.data() + k, sizeof v);
    if (v == count) {
      at = k;
      break;
    }
  }
  ASSERT_GT(at, 0u) << "the dexel count " << count << " is in the saved state";
  const std::uint64_t huge = ~0ull;
  std::memcpy(damaged.data() + at, &huge, sizeof huge);
  EXPECT_EQ(same.load_state(damaged.data(), damaged.size()), Result::invalid_input);
  EXPECT_EQ(same.update(sc.input_at(0.0), out), Result::ok);  // reset, usable
  EXPECT_EQ(out.t, 0.0);
}

// The compiled model (MuJoCo's mjModel) is shared: simulators built from one CompiledModel, and
// copies of a simulator, hold the same one (no copy of the model), and each runs as a simulator
// built alone from the model, bit for bit (==; the chattering Table 2 cut amplifies any
// difference). A copy made by assignment mid-cut runs on after its source is gone: nothing in it
// points into the source.
TEST(State, SimulatorsShareTheirCompiledModelAndCopiesRunOnAlone) {
  for (const bool general : {false, true}) {
    Scenario sc = analysis::table2_scenario();
    sc.depth = 0.03;
    sc.duration = 0.6;
    if (general) {
      sc.model.workpiece.general = true;
      sc.model.workpiece.spacing = 2e-4;
    }
    const char* what = general ? "general" : "single";
    const auto compiled = CompiledModel::compile(sc.model);
    Simulator a(compiled), b(compiled), alone(sc.model);
    EXPECT_EQ(a.compiled().get(), compiled.get()) << what;
    EXPECT_EQ(b.compiled().get(), compiled.get()) << what;
    EXPECT_EQ(compiled.use_count(), 3) << what;  // this test's handle, a and b
    EXPECT_NE(alone.compiled().get(), compiled.get()) << what;
    const std::size_t mid = sc.cycles() / 2, end = sc.cycles();
    const Trace ta = run(a, sc, 0, end);
    expect_identical(ta, run(b, sc, 0, end), what);
    expect_identical(ta, run(alone, sc, 0, end), what);

    auto source = std::make_unique<Simulator>(compiled);
    run(*source, sc, 0, mid);
    Simulator copy = *source;  // the whole simulator, by value
    EXPECT_EQ(copy.compiled().get(), compiled.get()) << what;
    source.reset();
    Trace tail = run(copy, sc, mid, end);
    Trace expected;
    expected.fx.assign(ta.fx.begin() + static_cast<std::ptrdiff_t>(mid), ta.fx.end());
    expected.fy.assign(ta.fy.begin() + static_cast<std::ptrdiff_t>(mid), ta.fy.end());
    expected.x.assign(ta.x.begin() + static_cast<std::ptrdiff_t>(mid), ta.x.end());
    expect_identical(expected, tail, what);
  }
}
