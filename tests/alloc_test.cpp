// Simulator::update makes no heap allocation after construction. This test binary replaces the
// global allocation functions with counting ones, builds simulators (which may allocate), then
// drives long runs through every path of the step: entry, adaptive insertion, exit and re-entry,
// spindle-speed changes, a stopped spindle, invalid input, capacity overflow, substeps, all three
// schemes and all structures, and asserts that the count did not move.
#include <gtest/gtest.h>
#include <fmt/format.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <new>
#include <chrono>
#include <thread>
#include <vector>

#include "dexelmill/c_api.h"
#include "dexelmill/process.hpp"
#include "fmu.hpp"
#include "dexelmill/config/scenario.hpp"
#include "dexelmill/simulator.hpp"

namespace {
// The allocations of the calling thread: the loop's. The HAL component's worker beside it
// (the stability tables, dexelmill_open's thread) allocates as it likes; the loop must not.
thread_local long g_allocations = 0;
}

void* operator new(std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  ++g_allocations;
  return std::malloc(n == 0 ? 1 : n);
}
void* operator new[](std::size_t n, const std::nothrow_t& t) noexcept { return operator new(n, t); }
void* operator new(std::size_t n, std::align_val_t a) {
  ++g_allocations;
  const std::size_t al = static_cast<std::size_t>(a);
  if (void* p = std::aligned_alloc(al, (n + al - 1) / al * al)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n, std::align_val_t a) { return operator new(n, a); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }

using namespace dexelmill;

namespace {

Model model_for(Scheme scheme, StructureKind kind, std::size_t capacity, int substeps) {
  Model m = table1_scenario().model;
  m.tool.teeth = 4;
  m.dt = 2e-4;
  m.substeps = substeps;
  m.scheme = scheme;
  m.workpiece.capacity = capacity;
  m.structure.kind = kind;
  if (kind == StructureKind::modal) {
    m.structure.mode_count = 2;
    m.structure.modes[0] = {0, 600.0, 0.03, 2e7};
    m.structure.modes[1] = {1, 700.0, 0.03, 3e7};
  }
  return m;
}

// Drives one simulator through a programme of cycles; returns the allocations counted meanwhile.
long drive(Simulator& sim) {
  Output out;
  const long before = g_allocations;
  double x = -0.01, rpm = 100.0;
  // 3 um per cycle, whatever the cycle: the programme stays inside the 0.2 m block (the stop at
  // cycle 50000 is at x = 0.095 m, in material).
  const double v = 3e-6;
  std::uint32_t flags = 0;
  double y = 0.0;
  for (int n = 0; n < 60000; ++n) {
    if (n == 20000) rpm = 3000.0;                  // speed change mid-cut
    if (n == 50000) rpm = 0.0;                     // stopped spindle, still feeding: halts
    const bool back = n >= 30000 && n < 35000;     // leave backwards, then re-enter
    x += back ? -2.0 * v : v;
    if (n >= 55000) y += v;                        // a feed in y: not representable
    Input in{x, y, rpm, 0.002};
    if (n % 9973 == 0) in.u_x = std::nan("");      // refused input
    sim.update(in, out);
    flags |= out.flags;
  }
  EXPECT_TRUE(flags & flag::invalid_input);
  EXPECT_TRUE(flags & flag::spindle_stopped_in_material);
  return g_allocations - before;
}

}  // namespace

TEST(NoAllocation, UpdateNeverAllocatesAfterConstruction) {
  for (Scheme scheme : {Scheme::arc, Scheme::instant, Scheme::paper}) {
    for (StructureKind kind : {StructureKind::rigid, StructureKind::sdof_x, StructureKind::modal}) {
      for (int substeps : {1, 5}) {
        Simulator sim(model_for(scheme, kind, 65536, substeps));
        EXPECT_EQ(drive(sim), 0) << to_string(scheme) << " " << to_string(kind) << " substeps " << substeps;
        EXPECT_GT(sim.field().size(), 250u);  // adaptive insertion happened
      }
    }
  }
}

// The general workpiece in the CNC adapters' process loop (direction from the machine, monitor,
// controller with a stability table): slots in x and y, an arc, a slot
// along -x beside the first, a reversal of the spindle (which halts), an interval overflow with two
// intervals per line (the hole takes both); no allocation after construction.
TEST(NoAllocation, TheGeneralWorkpieceNeverAllocates) {
  // first: the spindle's first turn, counter-clockwise (+1) or clockwise (-1: the process's one
  // simulator turns into the clockwise one then, its material rebuilt in place).
  for (StructureKind kind : {StructureKind::rigid, StructureKind::sdof_x, StructureKind::modal}) {
    for (int intervals : {8, 2}) {
     for (double first : {1.0, -1.0}) {
      Model m = model_for(Scheme::arc, kind, 1024, 5);
      m.workpiece.general = true;
      m.workpiece.spacing = 2e-4;
      m.workpiece.intervals = intervals;
      m.workpiece.outline = Outline::rectangle(0.0, 0.2, -0.05, 0.05);
      m.workpiece.outline.holes = {{{0.15, 0.0}, {0.16, 0.0}, {0.155, 0.01}}};
      ControlParams control;
      control.force_limit = 200.0;  // the adaptive feed acts too
      StabilityTable table{{1000.0, 3000.0}, {0.001, 0.004}, {}};
      Process sim(m, Process::Direction::from_machine, &control, table);
      ProcessOutput po;
      const Output& out = po.sim;
      const long before = g_allocations;
      std::uint32_t flags = 0;
      double x = -0.012, y = 0.0;
      for (int n = 0; n < 40000; ++n) {
        const double v = 1e-5;  // per 1 ms cycle: 10 mm/s
        if (n < 10000) {
          x += v;  // along +x to x = 0.088
        } else if (n < 15000) {
          y += v;  // along +y across the block's middle
        } else if (n < 25000) {
          const double a = (n - 15000) * 1e-4;  // an arc of radius 20 mm about (x - 0.02, y)
          x = 0.068 + 0.02 * std::cos(a);
          y = 0.05 + 0.02 * std::sin(a);
        } else if (y > 0.03) {
          y = std::max(0.03, y - v);  // down into the block
        } else {
          x -= v;  // along -x at y = 0.03: the lines along y now hold three pieces
        }
        const double rpm = n < 20 ? 0.0 : n < 35000 ? first * 2000.0 : -first * 2000.0;  // standing, turning, reversed: halts
        ProcessInput in{x, y, rpm, 0.002};
        if (n % 9973 == 0) in.u_x = std::nan("");
        sim.update(in, po);
        flags |= out.flags;
      }
      EXPECT_EQ(g_allocations - before, 0) << to_string(kind) << " intervals " << intervals;
      EXPECT_TRUE(flags & flag::spindle_reversed);
      EXPECT_TRUE(flags & flag::invalid_input);
      if (intervals == 2) {
        EXPECT_TRUE(flags & flag::intervals_exhausted);
      }
      EXPECT_LT(sim.simulator().grid().area(), 0.02);  // it cut
      EXPECT_EQ(sim.direction(), first > 0 ? 1 : -1);
     }
    }
  }
}

// The end mill: helical slices with runout, Kienzle's law and an axial force, on the single field
// (drive()'s programme) and on a layered 2.5D block (a ramp down through the layers, a step up and
// a second pass deeper, the layers entered on the ramp cleared by the end face).
TEST(NoAllocation, TheEndMillNeverAllocates) {
  for (StructureKind kind : {StructureKind::rigid, StructureKind::sdof_x}) {
    Model m = model_for(Scheme::arc, kind, 4096, 3);
    m.tool.helix = 30.0 * kPi / 180.0;
    m.tool.slices = 6;
    m.tool.runout[0] = 10e-6;
    m.tool.runout_offset = 5e-6;
    m.cutting.mt = 0.25;
    m.cutting.mr = 0.3;
    m.cutting.ka = 2e7;
    Simulator sim(m);
    EXPECT_EQ(drive(sim), 0) << to_string(kind);
    EXPECT_GT(sim.field(3).size(), 250u);  // every slice cut and inserted
  }
  // The layered block with a flat end mill and with a bull nose (corner 4 mm).
  for (double corner : {0.0, 0.004}) {
  const Scenario sc = parse_scenario(fmt::format(R"(
[tool]
radius = 0.01
teeth = 3
helix_deg = 30
slices = 4
corner_radius = {}
runout = [10.0e-6, 0.0, 0.0]
[cutting]
mt = 0.2
ka = 1.0e7
[workpiece]
outline = [[0.0, -0.05], [0.2, -0.05], [0.2, 0.05], [0.0, 0.05]]
z = [-0.02, 0.0]
spacing = 2.0e-4
[spindle]
rpm = 3000.0
[path]
start = [-0.012, 0.0]
feed = 0.01
[[path.segment]]
to = [0.1, 0.0]
depth = 0.0
depth_to = 0.004
[[path.segment]]
to = [0.1, 0.02]
depth = 0.0
[[path.segment]]
to = [-0.012, 0.02]
depth = 0.0
[[path.segment]]
to = [0.1, 0.02]
depth = 0.008
)",
                                                 corner),
                                     "layered.toml");
  Simulator sim(sc.model);
  Output out;
  const double v0 = sim.volume();
  const long before = g_allocations;
  std::uint32_t flags = 0;
  for (std::size_t n = 0; n <= sc.cycles(); ++n) {
    Input in = sc.input_at(static_cast<double>(n) * sc.model.cycle_time());
    if (n % 9973 == 0) in.u_x = std::nan("");
    sim.update(in, out);
    flags |= out.flags;
  }
  EXPECT_EQ(g_allocations - before, 0);
  EXPECT_TRUE(flags & flag::invalid_input);
  EXPECT_FALSE(flags & flag::halting);
  EXPECT_LT(sim.volume(), v0 - 1e-6) << corner;  // it cut (more than 1 cm^3)
  }
}

// Saving, restoring and copying the state (a fork, an FMU's get/set state) allocate nothing: the
// vectors are refilled within the capacity reserved at set-up.
TEST(NoAllocation, SavingRestoringAndCopyingTheStateNeverAllocate) {
  for (bool general : {false, true}) {
    Model m = model_for(Scheme::arc, StructureKind::sdof_x, 4096, 1);
    m.tool.helix = 0.4;
    m.tool.slices = 3;
    if (general) {
      m.workpiece.general = true;
      m.workpiece.spacing = 5e-4;
    }
    Simulator sim(m), other(m);
    std::vector<unsigned char> buffer(sim.state_capacity());
    Output out;
    for (int n = 0; n < 3000; ++n) sim.update({-0.012 + n * 1e-5, 0.0, 3000.0, 0.002}, out);  // inserts dexels
    const long before = g_allocations;
    const std::size_t bytes = sim.save_state(buffer.data(), buffer.size());
    for (int n = 3000; n < 4000; ++n) sim.update({-0.012 + n * 1e-5, 0.0, 3000.0, 0.002}, out);
    EXPECT_EQ(other.copy_state_from(sim), Result::ok);  // more dexels than `other` had
    EXPECT_EQ(sim.load_state(buffer.data(), bytes), Result::ok);
    EXPECT_EQ(other.load_state(buffer.data(), bytes), Result::ok);
    EXPECT_EQ(g_allocations - before, 0) << general;
    EXPECT_GT(bytes, 0u);
  }
}

// The FMU's doStep (several cycles per communication step, a refused NaN input with its log
// message, a halted cut) and its state save/restore into preallocated bytes: no allocation once
// initialised.
TEST(NoAllocation, TheFmuStepAndStateNeverAllocate) {
  static char last[1024];
  const auto log = [](void*, const char*, fmu::Status, const char*, const char* message) {
    std::snprintf(last, sizeof last, "%s", message);  // no allocation here either
  };
  fmu::Instance f("alloc", std::string(DEXELMILL_SOURCE_DIR) + "/examples/", log, nullptr);
  const auto vr = [](const char* name) {
    for (const auto& v : fmu::variables()) {
      if (v.name == name) return v.vr;
    }
    return 0u;
  };
  ASSERT_EQ(f.enter_initialization(), fmu::Status::ok);
  ASSERT_EQ(f.set_string(vr("scenario_file"), "table2.toml"), fmu::Status::ok);
  ASSERT_EQ(f.set_real(vr("spindle_rpm"), 600.0), fmu::Status::ok);
  ASSERT_EQ(f.set_real(vr("depth"), 0.03), fmu::Status::ok);
  ASSERT_EQ(f.exit_initialization(), fmu::Status::ok) << last;
  std::vector<std::uint8_t> state(f.state_size());
  const double cycle = 2e-4;  // table2.toml: dt, one substep
  double t = 0.0, x = -0.012, x_saved = 0.0;
  long counted = 0;
  for (int n = 0; n < 2000; ++n) {
    x += 3 * cycle * 0.01;
    const long before = g_allocations;
    f.set_real(vr("u_x"), n == 700 ? std::nan("") : x);
    const fmu::Status s = f.do_step(t, 3 * cycle);
    if (n == 1000) {
      f.save_state(state.data(), state.size());
      x_saved = x;
    }
    if (n == 1500) {
      f.load_state(state.data(), state.size());
      x = x_saved;  // the path goes on from the restored state's position
    }
    counted += g_allocations - before;
    if (n == 700) {
      EXPECT_EQ(s, fmu::Status::warning);
    }
    t = n == 1500 ? f.time() : t + 3 * cycle;
  }
  EXPECT_EQ(counted, 0);
  EXPECT_NE(std::strstr(last, "refused"), nullptr) << last;
}

TEST(NoAllocation, TheHalComponentsUpdateWithTheControlNeverAllocates) {
  // dexelmill_update as the HAL component calls it, on the HIL scenario (general workpiece, the
  // stability table of machine.spindle_rpm, the adaptive feed's limit): the Table 2 slot at
  // 30 mm chatters, the flag rises, the control sets the override and the spindle follows it
  // (as halui would), the adaptive feed runs; no allocation in any of it. The controller also asks
  // for the table of the engagement it measures, which the worker computes beside the loop.
  char error[512];
  dexelmill_handle* h = dexelmill_open(DEXELMILL_SOURCE_DIR "/adapters/linuxcnc/hil.toml", error, sizeof error);
  ASSERT_NE(h, nullptr) << error;
  // The stability table is computed on a thread of its own (which allocates): wait for it, as the
  // HIL driver waits for dexelmill.table-ready before it starts the programme.
  while (dexelmill_control_ready(h) == 0) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  dexelmill_input in{};
  dexelmill_output o{};
  double override_seen = 1.0, feed_seen = 1.0;
  int flagged = 0;
  const long before = g_allocations;
  for (int n = 0; n < 8000; ++n) {
    in.x_cmd = -15.0 + 0.02 * n;  // mm: 20 mm/s at 1 ms
    in.y_cmd = 0.0;
    in.z_cmd = -30.0;
    in.rpm_programmed = 600.0;
    in.rpm = -600.0 * o.ctl_override;  // dexelmill's sign: < 0 clockwise (M3)
    in.on = 1;
    dexelmill_update(h, &in, &o);
    flagged |= o.chatter_on;
    override_seen = std::min(override_seen, o.ctl_override);
    feed_seen = std::min(feed_seen, o.ctl_feed_scale);
  }
  const long counted = g_allocations - before;
  dexelmill_close(h);
  EXPECT_EQ(counted, 0);
  EXPECT_TRUE(flagged);
  EXPECT_LT(override_seen, 1.0);
  EXPECT_LT(feed_seen, 1.0);
}

TEST(NoAllocation, CapacityOverflowIsFlaggedWithoutAllocating) {
  Simulator sim(model_for(Scheme::arc, StructureKind::rigid, 210, 1));
  Output out;
  const long before = g_allocations;
  Result worst = Result::ok;
  for (int n = 0; n < 20000; ++n) {
    const Result r = sim.update({-0.01 + n * 4e-6, 0.0, 100.0, 0.002}, out);
    if (r == Result::capacity_reached) worst = r;
  }
  EXPECT_EQ(g_allocations - before, 0);
  EXPECT_EQ(worst, Result::capacity_reached);
  EXPECT_EQ(sim.field().size(), 210u);
}

TEST(NoAllocation, TheCounterCounts) {
  // The replacement is active: a vector allocates and is counted (guards against a test that
  // cannot fail).
  // The pointers escape through a volatile store, so that the compiler may not elide the
  // new/delete pairs (C++14 allows it for new-expressions; g++ 12 did it for the outer one).
  const long before = g_allocations;
  static std::vector<int>* volatile escape = nullptr;
  escape = new std::vector<int>(100);
  EXPECT_EQ(escape->size(), 100u);
  delete escape;
  EXPECT_GE(g_allocations - before, 2);
}
