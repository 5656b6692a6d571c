// Cost of one Simulator::update for the paper's Table 3 set-ups (full slot, v_x = 0.02 m/s,
// 200 initial dexels over 0.1 m), after the dexel field has settled (2 s simulated first).
//   dexelmill_bench --benchmark_filter=Table3
#include <benchmark/benchmark.h>

#include <unistd.h>

#include "dexelmill/analysis/run.hpp"
#include "dexelmill/analysis/stability.hpp"
#include "dexelmill/config/scenario.hpp"
#include "dexelmill/simulator.hpp"

using namespace dexelmill;

namespace {

Scenario table3(int teeth, double dt, double rpm, Scheme scheme) {
  Scenario sc = table1_scenario();
  sc.model.tool.teeth = teeth;
  sc.model.dt = dt;
  sc.model.scheme = scheme;
  sc.model.workpiece.x_end = 100.0;  // never runs out of material
  sc.rpm = rpm;
  sc.feed = 0.02;
  return sc;
}

void run_update(benchmark::State& state, Scheme scheme) {
  const int teeth = static_cast<int>(state.range(0));
  const double dt = static_cast<double>(state.range(1)) * 1e-6;
  const double rpm = static_cast<double>(state.range(2));
  const Scenario sc = table3(teeth, dt, rpm, scheme);
  Simulator sim(sc.model);
  Output out;
  std::size_t n = 0;
  const std::size_t settle = static_cast<std::size_t>(2.0 / dt);
  for (; n <= settle; ++n) sim.update(sc.input_at(static_cast<double>(n) * dt), out);
  for (auto _ : state) {
    sim.update(sc.input_at(static_cast<double>(n++) * dt), out);
    benchmark::DoNotOptimize(out.fx);
  }
  state.counters["dexels"] = static_cast<double>(out.dexels);
  // Real-time factor of the step alone: seconds of CPU per second simulated.
  state.counters["rtf"] = benchmark::Counter(static_cast<double>(state.iterations()) * dt,
                                             benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

void Table3Arc(benchmark::State& s) { run_update(s, Scheme::arc); }

// One update per iteration after 2 s simulated; before cycle `last` (0: never) the run goes back to
// its start, outside the timing (a workpiece that would run out). Sets the rtf counter.
void timed_updates(benchmark::State& state, Simulator& sim, const Scenario& sc, double dt, std::size_t last) {
  Output out;
  std::size_t n = 0;
  const std::size_t settle = static_cast<std::size_t>(2.0 / dt);
  const auto start = [&] {
    sim.reset();
    for (n = 0; n <= settle; ++n) sim.update(sc.input_at(static_cast<double>(n) * dt), out);
  };
  start();
  if (out.flags & flag::halting) {
    // A halted run cuts nothing: its time would say nothing about the model's speed.
    state.SkipWithError("the run halts (a halting flag after 2 s): not timed");
    return;
  }
  for (auto _ : state) {
    if (last > 0 && n >= last) {
      state.PauseTiming();
      start();
      state.ResumeTiming();
    }
    sim.update(sc.input_at(static_cast<double>(n++) * dt), out);
    benchmark::DoNotOptimize(out.fx);
  }
  state.counters["rtf"] = benchmark::Counter(static_cast<double>(state.iterations()) * dt,
                                             benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

// The same cells on the general workpiece (two families of lines at R / 50, several intervals
// each), side by side with Table3Arc in one run. Its block is 0.5 m long (the lines along y
// cover it): the run is reset, outside the timing, before the tool reaches its end.
void Table3General(benchmark::State& state) {
  const int teeth = static_cast<int>(state.range(0));
  const double dt = static_cast<double>(state.range(1)) * 1e-6;
  const double rpm = static_cast<double>(state.range(2));
  Scenario sc = table3(teeth, dt, rpm, Scheme::arc);
  sc.model.workpiece.x_end = 0.5;
  sc.model.workpiece.general = true;
  sc.model.workpiece.spacing = sc.model.tool.radius / kDefaultSpacingPerRadius;  // the default
  Simulator sim(sc.model);
  timed_updates(state, sim, sc, dt, static_cast<std::size_t>(20.0 / dt));  // x = 0.39 m
}

// The 60 x 40 mm pocket (adapters/linuxcnc/gcode/pocket.ngc through rs274, on
// hil.toml: N = 10, 600 rpm, dt = 0.2 ms, SDOF structure), the whole programme per
// iteration: rtf = CPU seconds per simulated second.
void Pocket(benchmark::State& state) {
  if (access("/usr/bin/rs274", X_OK) != 0) {
    state.SkipWithError("rs274 (linuxcnc-uspace) not installed");
    return;
  }
  const std::string dir = std::string(DEXELMILL_SOURCE_DIR) + "/adapters/linuxcnc/";
  const Scenario sc = load_scenario(dir + "hil.toml", {"path.gcode=\"" + dir + "gcode/pocket.ngc\""});
  Simulator sim(sc.model);
  Output out;
  const std::size_t cycles = sc.cycles();
  for (auto _ : state) {
    sim.reset();
    for (std::size_t n = 0; n <= cycles; ++n) sim.update(sc.input_at(static_cast<double>(n) * sc.model.cycle_time()), out);
    benchmark::DoNotOptimize(out.fx);
  }
  state.counters["rtf"] = benchmark::Counter(static_cast<double>(state.iterations()) * static_cast<double>(cycles) *
                                                 sc.model.cycle_time(),
                                             benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
void Table3Paper(benchmark::State& s) { run_update(s, Scheme::paper); }

void table3_args(benchmark::internal::Benchmark* b) {
  for (int teeth : {2, 10})
    for (int dt_us : {1000, 200})
      for (int rpm : {100, 200, 500, 1000, 2000, 5000, 10000}) b->Args({teeth, dt_us, rpm});
  b->ArgNames({"N", "dt_us", "rpm"});
}

// Step cost against the number of dexels in the field (N = 4, 2000 rpm, 0.2 ms).
void DexelCount(benchmark::State& state) {
  Scenario sc = table3(4, 2e-4, 2000, Scheme::arc);
  sc.model.workpiece.initial_dexels = static_cast<int>(state.range(0));
  sc.model.workpiece.capacity = static_cast<std::size_t>(state.range(0)) * 2 + 1024;
  Simulator sim(sc.model);
  Output out;
  std::size_t n = 0;
  for (; n <= 5000; ++n) sim.update(sc.input_at(static_cast<double>(n) * 2e-4), out);
  for (auto _ : state) {
    sim.update(sc.input_at(static_cast<double>(n++) * 2e-4), out);
    benchmark::DoNotOptimize(out.fx);
  }
  state.counters["dexels"] = static_cast<double>(out.dexels);
}

// Step cost against the number of teeth (2000 rpm, 0.2 ms).
void Teeth(benchmark::State& state) {
  const Scenario sc = table3(static_cast<int>(state.range(0)), 2e-4, 2000, Scheme::arc);
  Simulator sim(sc.model);
  Output out;
  std::size_t n = 0;
  for (; n <= 5000; ++n) sim.update(sc.input_at(static_cast<double>(n) * 2e-4), out);
  for (auto _ : state) {
    sim.update(sc.input_at(static_cast<double>(n++) * 2e-4), out);
    benchmark::DoNotOptimize(out.fx);
  }
}

// The end mill (the cell: N = 4, 2000 rpm, dt = 0.2 ms, full slot, a = 10 mm): helix
// 30 deg in range(0) slices, range(1): 0 linear law, 1 Kienzle's law with runout; range(2): 1 the
// general workpiece. Counters: rtf, and the cost of one slice's step (s) = time / slices.
void Slices(benchmark::State& state) {
  const int slices = static_cast<int>(state.range(0));
  const bool kienzle = state.range(1) != 0;
  const bool general = state.range(2) != 0;
  const double dt = 2e-4;
  Scenario sc = table3(4, dt, 2000, Scheme::arc);
  sc.model.tool.helix = 30.0 * kPi / 180.0;
  sc.model.tool.slices = slices;
  sc.model.workpiece.capacity = 2048;
  if (kienzle) {
    sc.model.cutting.mt = 0.25;
    sc.model.cutting.mr = 0.3;
    sc.model.tool.runout[0] = 10e-6;
  }
  if (general) {
    sc.model.workpiece.x_end = 0.5;
    sc.model.workpiece.general = true;
    sc.model.workpiece.spacing = sc.model.tool.radius / kDefaultSpacingPerRadius;
  }
  Simulator sim(sc.model);
  timed_updates(state, sim, sc, dt, general ? static_cast<std::size_t>(20.0 / dt) : 0);
  state.counters["s_per_slice"] = benchmark::Counter(static_cast<double>(state.iterations()) * slices,
                                                     benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["state_MB"] = static_cast<double>(sim.state_bytes()) * 1e-6;
}

void slices_args(benchmark::internal::Benchmark* b) {
  for (int n : {1, 2, 5, 10, 20, 40}) b->Args({n, 0, 0});
  b->Args({10, 1, 0});
  b->Args({1, 0, 1});
  b->Args({10, 0, 1});
  b->ArgNames({"slices", "kienzle_runout", "general"});
}

// The chatter control's stability table at load (issue 27 item 3: <= 2 s on two cores for the
// most modes and speeds the keys allow): examples/finishing_pass.toml's straight cut (a slot, N 4,
// R 6 mm) with range(0) modes alternating x/y at 300 + 170 k Hz (damping 0.03, 5e7 N/m), 2001
// speeds over range(3)-15000 rev/min, range(1): helix (deg), range(2): a variable pitch, 1:
// 80/100/80/100 deg (sdm's period half a revolution), 2: 70/80/100/110 deg (a revolution). Two
// threads; counters: the speeds sdm computed.
void TableAtLoad(benchmark::State& state) {
  Scenario sc = load_scenario(std::string(DEXELMILL_SOURCE_DIR) + "/examples/finishing_pass.toml");
  const int modes = static_cast<int>(state.range(0));
  sc.model.structure.kind = StructureKind::modal;
  sc.model.structure.mode_count = modes;
  for (int k = 0; k < modes; ++k) sc.model.structure.modes[static_cast<std::size_t>(k)] = {k % 2, 300.0 + 170.0 * k, 0.03, 5e7};
  sc.model.tool.helix = static_cast<double>(state.range(1)) * kPi / 180.0;
  if (state.range(2) != 0) {
    // 1: 80/100/80/100 deg (repeating every two teeth), 2: 70/80/100/110 deg (a revolution).
    const double repeating[3] = {80.0, 100.0, 80.0}, irregular[3] = {70.0, 80.0, 100.0};
    sc.model.tool.pitch = {};
    for (int j = 1; j < 4; ++j) {
      sc.model.tool.pitch[static_cast<std::size_t>(j)] = (state.range(2) == 1 ? repeating : irregular)[j - 1] * kPi / 180.0;
    }
  }
  ControlParams c = sc.control;
  c.speeds = 2001;
  c.rpm_min = static_cast<double>(state.range(3));
  c.rpm_max = 15000.0;
  const StabilityProblem problem = sc.straight_cut();
  std::size_t computed = 0;
  for (auto _ : state) {
    const dexelmill::StabilityTable t = analysis::stability_table(problem, c, nullptr, 2);
    computed = t.computed;
    benchmark::DoNotOptimize(t.depth.data());
  }
  state.counters["computed"] = static_cast<double>(computed);
}

}  // namespace

BENCHMARK(TableAtLoad)
    ->Args({1, 0, 0, 3000})
    ->Args({4, 0, 0, 3000})
    ->Args({16, 0, 0, 3000})
    ->Args({16, 30, 0, 3000})
    ->Args({16, 0, 1, 3000})
    ->Args({16, 0, 2, 3000})
    ->Args({16, 0, 0, 500})
    ->Args({16, 0, 1, 500})
    ->Args({16, 0, 2, 500})
    ->ArgNames({"modes", "helix_deg", "variable_pitch", "rpm_min"})
    ->Unit(benchmark::kSecond)
    ->UseRealTime()
    ->Iterations(1)
    ->Repetitions(3);
BENCHMARK(Table3Arc)->Apply(table3_args);
BENCHMARK(Slices)->Apply(slices_args);
BENCHMARK(Table3Paper)->Apply(table3_args);
BENCHMARK(Table3General)->Apply(table3_args);
BENCHMARK(Pocket)->Unit(benchmark::kMillisecond);
BENCHMARK(DexelCount)->RangeMultiplier(4)->Range(200, 51200);
BENCHMARK(Teeth)->DenseRange(1, 16, 3);

BENCHMARK_MAIN();
