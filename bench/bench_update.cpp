// Cost of one Simulator::update for the paper's Table 3 set-ups (full slot, v_x = 0.02 m/s,
// 200 initial dexels over 0.1 m), after the dexel field has settled (2 s simulated first).
//   dexelmill_bench --benchmark_filter=Table3
#include <benchmark/benchmark.h>

#include "dexelmill/scenario.hpp"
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

}  // namespace

BENCHMARK(Table3Arc)->Apply(table3_args);
BENCHMARK(Table3Paper)->Apply(table3_args);
BENCHMARK(DexelCount)->RangeMultiplier(4)->Range(200, 51200);
BENCHMARK(Teeth)->DenseRange(1, 16, 3);

BENCHMARK_MAIN();
