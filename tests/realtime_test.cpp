// Real-time features: automatic substeps at a fixed cycle, the Table 3 set-up, the fixed-cycle
// runner's accounting. No test here asserts a speed: speed is measured by `dexelmill bench rtf`
// and the Google Benchmark suite.
#include <gtest/gtest.h>

#include <algorithm>

#include <cmath>

#include "dexelmill/validation/realtime.hpp"
#include "dexelmill/config/scenario.hpp"
#include "dexelmill/simulator.hpp"

using namespace dexelmill;
using namespace dexelmill::analysis;

TEST(Substeps, AutomaticSubstepsKeepTheErrorsWithinFig9LimitsTo20000Rpm) {
  // The acceptance: at a fixed 1 ms cycle, E_mean < 5 % and E_max < 10 % up to 20000 rpm.
  const auto points = validate_substeps(1e-3, 3.0, 2, nullptr);
  int checked = 0;
  for (const auto& p : points) {
    if (p.variant.find("per step") == std::string::npos) continue;
    EXPECT_LT(p.e_max_percent, 10.0) << p.variant << " " << p.rpm;
    EXPECT_LT(p.e_mean_percent, 5.0) << p.variant << " " << p.rpm;
    ++checked;
    if (p.rpm == 20000) {
      EXPECT_NEAR(p.mean_substeps, 40.0, 0.5);  // 120 deg per cycle / 3 deg
    }
  }
  EXPECT_EQ(checked, 40);
  // Without substeps the paper's scheme fails there, as its Fig. 9 says it must.
  for (const auto& p : points) {
    if (p.variant == "paper, 1 step per cycle" && p.rpm == 20000) {
      EXPECT_GT(p.e_mean_percent, 5.0);
    }
  }
}

TEST(Substeps, StepLogAndCycleMeans) {
  Model m = table1_scenario().model;
  m.max_angle_per_step = 3.0 * M_PI / 180.0;
  m.max_substeps = 8;  // 20 wanted at 10000 rpm and 1 ms (60 deg per cycle): limited, and flagged
  Simulator sim(m);
  std::vector<StepRecord> log(8);
  sim.set_step_log(log.data(), log.size());
  Output out;
  sim.update({-0.01, 0.0, 10000.0, 0.01}, out);
  for (int n = 1; n < 1500; ++n) sim.update({-0.01 + n * 1e-5, 0.0, 10000.0, 0.01}, out);
  EXPECT_EQ(out.steps_in_cycle, 8u);
  EXPECT_TRUE(out.flags & flag::substeps_limited);
  double mean = 0.0;
  for (const auto& r : log) mean += r.fx / 8.0;
  EXPECT_NEAR(out.fx_mean, mean, 1e-9);
  EXPECT_EQ(out.fx, log[7].fx);
  EXPECT_NEAR(log[7].t, out.t, 1e-12);
}

TEST(Substeps, RefusedOutsideTheirRange) {
  Model m;
  m.max_angle_per_step = 100.0 * M_PI / 180.0;
  EXPECT_THROW(m.validate(), ConfigError);
  m.max_angle_per_step = 0.05;
  m.substeps = 10;
  m.max_substeps = 5;
  EXPECT_THROW(m.validate(), ConfigError);
}

TEST(Table3, DexelCountsOfThePaperAreReproduced) {
  // Every cell of the paper's Table 3 is simulated for its 10 s; the adaptive insertion must end
  // with the paper's dexel count N_D within 12 % (README: "within about 10 %"; measured -9 % to
  // +10 %: the paper does not say how it spreads its 200 initial dexels, nor its tolerance).
  const auto cells = table3_cells();
  ASSERT_EQ(cells.size(), 28u);  // 2 step sizes x 2 tooth counts x 7 speeds
  for (const auto& c : cells) {
    const Scenario sc = table3_scenario(c.teeth, c.dt, c.rpm, 10.0);
    Simulator sim(sc.model);
    Output out;
    for (std::size_t i = 0; i <= sc.cycles(); ++i) sim.update(sc.input_at(static_cast<double>(i) * c.dt), out);
    EXPECT_NEAR(out.dexels, c.paper_dexels, 0.12 * c.paper_dexels)
        << "N = " << c.teeth << ", dt = " << c.dt << " s, " << c.rpm << " rpm";
  }
}

TEST(Table3, DefaultCapacityHoldsTheHardestCell) {
  // The hardest cell for the count (N = 2, 0.2 ms, 100 rpm) ends near 1700 dexels after 10 s; the
  // default capacity, 65536, holds it with room to spare, and no insertion is refused.
  const Scenario sc = table3_scenario(2, 2e-4, 100, 10.0);
  Simulator sim(sc.model);
  Output out;
  std::uint32_t flags = 0;
  for (std::size_t i = 0; i <= sc.cycles(); ++i) {
    sim.update(sc.input_at(static_cast<double>(i) * 2e-4), out);
    flags |= out.flags;
  }
  EXPECT_EQ(flags & flag::capacity_reached, 0u);
  EXPECT_LT(out.dexels * 10u, sc.model.workpiece.capacity);
}

TEST(FixedCycle, RunnerAccountsForEveryCycle) {
  Scenario sc = table3_scenario(4, 1e-3, 2000, 0.3);
  RtOptions opt;
  opt.cycle = 1e-3;
  opt.duration = 0.3;
  const RtReport r = run_fixed_cycle(sc, opt);
  EXPECT_EQ(r.cycles, 300u);
  ASSERT_EQ(r.compute_s.size(), 300u);
  ASSERT_EQ(r.latency_s.size(), 300u);
  // The report's figures are those of the recorded cycles, recomputed here independently.
  std::vector<double> c = r.compute_s;
  std::sort(c.begin(), c.end());
  EXPECT_DOUBLE_EQ(r.compute_max_s, c.back());
  EXPECT_GE(r.compute_median_s, c[149]);
  EXPECT_LE(r.compute_median_s, c[150]);
  const auto over = static_cast<std::size_t>(std::count_if(r.compute_s.begin(), r.compute_s.end(),
                                                            [&](double t) { return t > opt.cycle; }));
  EXPECT_EQ(r.missed_by_compute, over);  // a cycle whose compute time exceeds the cycle
  // How fast the cycles are is the benchmarks' business (dexelmill bench rtf, bench/), not a unit
  // test's: a loaded machine or a sanitizer build would fail a wall-clock bound here.
  EXPECT_GT(r.compute_median_s, 0.0);
}

TEST(FixedCycle, DurationsParse) {
  EXPECT_DOUBLE_EQ(parse_duration("1ms", "--cycle"), 1e-3);
  EXPECT_DOUBLE_EQ(parse_duration("250us", "--cycle"), 250e-6);
  EXPECT_DOUBLE_EQ(parse_duration("10s", "--duration"), 10.0);
  EXPECT_DOUBLE_EQ(parse_duration("0.5", "--duration"), 0.5);
  EXPECT_THROW(parse_duration("fast", "--cycle"), ConfigError);
  EXPECT_THROW(parse_duration("1h", "--cycle"), ConfigError);
  EXPECT_THROW(parse_duration("-1ms", "--cycle"), ConfigError);
}

TEST(Table3, TheWorstCellExampleIsTheBenchCell) {
  // examples/table3_worst.toml is offered to look at one run of the bench's hardest cell; it must
  // be that cell (same model inputs as table3_scenario), and it cuts about 16 dexels per step
  // after full immersion (docs/performance.md), between 10 and 20 here: 10 teeth, half of them in the cut,
  // each crossing some 3 dexels of 0.5 mm in its 2.1 mm of arc per step.
  const Scenario ex = load_scenario(std::string(DEXELMILL_EXAMPLES) + "/table3_worst.toml");
  const Scenario cell = table3_scenario(10, 2e-4, 10000, 10.0);
  EXPECT_EQ(ex.model.tool.teeth, cell.model.tool.teeth);
  EXPECT_EQ(ex.model.tool.radius, cell.model.tool.radius);
  EXPECT_EQ(ex.model.dt, cell.model.dt);
  EXPECT_EQ(ex.rpm, cell.rpm);
  EXPECT_EQ(ex.feed, cell.feed);
  EXPECT_EQ(ex.depth, cell.depth);
  EXPECT_EQ(ex.start.x, cell.start.x);
  EXPECT_EQ(ex.model.workpiece.initial_dexels, cell.model.workpiece.initial_dexels);
  EXPECT_EQ(ex.model.workpiece.y_begin, cell.model.workpiece.y_begin);
  EXPECT_EQ(ex.model.workpiece.y_end, cell.model.workpiece.y_end);
  EXPECT_EQ(ex.model.scheme, cell.model.scheme);
  EXPECT_EQ(ex.duration, cell.duration);

  Simulator sim(ex.model);
  Output out;
  double cut = 0.0;
  int counted = 0;
  for (std::size_t i = 0; i <= 15000; ++i) {  // 3 s: full immersion after ~0.5 s
    sim.update(ex.input_at(static_cast<double>(i) * ex.model.dt), out);
    if (i > 5000) {
      cut += out.cutting_dexels;
      ++counted;
    }
  }
  EXPECT_GT(cut / counted, 10.0);
  EXPECT_LT(cut / counted, 20.0);
}
