// What the adapters promise beyond their own importers' checks: the FMU's `result` and `flags`
// descriptions come from the code's tables, and the C API (the HAL component's) keeps every
// process step within a tooth pitch whatever speed the CNC commands.
#include <gtest/gtest.h>

#include <bit>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>
#include <fmt/format.h>
#include <fstream>
#include <iterator>
#include <string>
#include <thread>
#include <unistd.h>

#include "dexelmill/analysis/lobes.hpp"
#include "dexelmill/c_api.h"
#include "dexelmill/config/scenario.hpp"
#include "dexelmill/control.hpp"
#include "dexelmill/status.hpp"
#include "fmu.hpp"

using namespace dexelmill;

namespace {

// The description attribute of variable `name` in a modelDescription.xml.
std::string description_of(const std::string& xml, const std::string& name) {
  const std::size_t at = xml.find("name=\"" + name + "\"");
  if (at == std::string::npos) return "";
  const std::size_t d = xml.find("description=\"", at) + 13;
  return xml.substr(d, xml.find('"', d) - d);
}

// A scenario file of its own (unique: tests run in parallel), removed at the end.
struct TempScenario {
  std::string path;
  explicit TempScenario(const std::string& text) {
    char name[] = "/tmp/dexelmill_adapters_XXXXXX.toml";
    const int fd = mkstemps(name, 5);
    if (fd >= 0) close(fd);
    path = name;
    std::ofstream(path) << text;
  }
  ~TempScenario() { std::remove(path.c_str()); }
};

// The commanded path of the "auto follows any path" tests at the distance s (m) along it: at
// 50 mm/s in from -x for 30 mm, then on a 40 mm radius turning towards +y.
Vec2 entry_then_arc(double s) {
  if (s < 0.03) return {-0.012 + s, 0.0};
  const double a = (s - 0.03) / 0.04;
  return {0.018 + 0.04 * std::sin(a), 0.04 * (1.0 - std::cos(a))};
}

// The FMU tests' scenario: a 4-tooth 20 mm end mill 5 mm deep at 2000 rpm, rigid, from -x into a
// 200 x 100 mm block; `spindle` and `workpiece`: more keys of those tables.
std::string fmu_slot_scenario(const std::string& spindle, const std::string& workpiece) {
  return "[tool]\nradius = 0.01\nteeth = 4\n[cutting]\ndepth = 0.005\n[spindle]\nrpm = 2000.0\n" + spindle +
         "[path]\nstart = [-0.012, 0.0]\n[workpiece]\nx = [0.0, 0.2]\ny = [-0.05, 0.05]\n" + workpiece +
         "[structure]\nmodel = \"rigid\"\n[simulation]\ndt = 2.0e-4\n";
}

}  // namespace

TEST(Fmu, ResultAndFlagsAreDescribedFromTheCodesTables) {
  for (int version : {2, 3}) {
    const std::string xml = fmu::model_description(version);
    const std::string result = description_of(xml, "result"), flags = description_of(xml, "flags");
    for (const ResultText& r : result_texts()) {
      EXPECT_NE(result.find(fmt::format(" {} {}", static_cast<int>(r.result), r.name)), std::string::npos) << result;
    }
    for (const FlagText& f : flag_texts()) {
      EXPECT_NE(flags.find(fmt::format(" {} {}", f.bit, f.name)), std::string::npos) << flags;
    }
  }
  // The tables hold every Result once, in order, and each flag bit once, by bit (bits 0 to 8).
  int expected = 0;
  for (const ResultText& r : result_texts()) EXPECT_EQ(static_cast<int>(r.result), expected++) << r.name;
  EXPECT_EQ(expected, static_cast<int>(Result::halted) + 1);
  EXPECT_STREQ(to_string(Result::halted), "halted");
  std::uint32_t all = 0;
  for (const FlagText& f : flag_texts()) {
    EXPECT_EQ(std::popcount(f.bit), 1) << f.name;
    EXPECT_GT(f.bit, all) << f.name;  // after every bit before it
    all |= f.bit;
  }
  EXPECT_EQ(all, (1u << 9) - 1);
}

// At 97000 rpm a 0.2 ms cycle turns the spindle by 116.4 deg, 3.2 pitches of the ten-tooth tool:
// the C API substeps (4 steps of 29.1 deg) and the full slot's mean torque is the power balance
// k_t a (2 R v) / omega. Tolerance 1 %: the balance holds within 0.1 % up to 0.99 pitch per step
// (`dexelmill run`, 5400-5900 rpm at 1 ms), and the 400 samples of the torque at quasi-random
// phases of its tooth-period ripple (about 3 %) average it to better than 0.5 %. With
// simulation.max_substeps = 1 the step passes 3.2 teeth: flagged, and max_rpm says from where.
TEST(CApi, ASpindleFasterThanOneStepPerPitchIsSubstepped) {
  const auto scenario = [](int max_substeps) {
    return fmt::format(R"([tool]
radius = 0.01
teeth = 10
[cutting]
kt = 1.0e8
kr = 0.6e8
[workpiece]
x = [0.0, 0.2]
y = [-0.05, 0.05]
dexels = 200
[structure]
model = "rigid"
[simulation]
dt = 2.0e-4
max_substeps = {}
[machine]
units = "m"
top_z = 0.0
)",
                       max_substeps);
  };
  const double rpm = 97000.0, v = 0.02, dt = 2e-4;
  for (int max_substeps : {64, 1}) {
    const TempScenario file(scenario(max_substeps));
    char error[512] = "";
    dexelmill_handle* h = dexelmill_open(file.path.c_str(), error, sizeof error);
    ASSERT_NE(h, nullptr) << error;
    dexelmill_input in{};
    dexelmill_output o{};
    in.rpm = -rpm;  // dexelmill's sign: < 0 clockwise (M3); the full slot is symmetric
    in.on = 1;
    in.z_cmd = -0.01;  // 10 mm deep
    double torque = 0.0;
    int samples = 0, unreliable = 0;
    for (int j = 0; j <= 3000; ++j) {
      in.x_cmd = -0.01 + v * j * dt;
      ASSERT_EQ(dexelmill_update(h, &in, &o), 0) << j;
      unreliable += o.step_unreliable;
      if (j * dt > 0.52) {  // the full slot from 0.5 s
        torque += o.tq;
        ++samples;
      }
    }
    const double omega = rpm * 2.0 * M_PI / 60.0, expected = 1e8 * 0.01 * (2 * 0.01 * v) / omega;
    // The highest speed within the pitch: 36 deg per step, max_substeps steps per 0.2 ms cycle.
    EXPECT_NEAR(o.rpm_within_pitch, 0.1 * max_substeps / dt * 60.0, 1e-9 * o.rpm_within_pitch);
    if (max_substeps == 64) {
      EXPECT_NEAR(std::abs(torque / samples) / expected, 1.0, 0.01);
      EXPECT_EQ(unreliable, 0);
      EXPECT_EQ(o.flag_bits & flag::unreliable_step, 0u);
    } else {
      EXPECT_EQ(unreliable, 3000);  // every cycle after the placing one
      EXPECT_NE(o.flag_bits & flag::step_exceeds_pitch, 0u);
    }
    dexelmill_close(h);
  }
}

// The CNC commands the path: a plain rectangle with "auto" (which a file would run on the paper's
// single field, along x only) follows an arc in the loop: no halt, and the tool cuts on the arc.
// An explicit "single" is kept, and the arc halts it.
TEST(CApi, AutoFollowsAnyPathTheMachineCommands) {
  for (const char* model : {"", "model = \"single\"\n"}) {
    const TempScenario file(fmt::format(R"([tool]
radius = 0.01
teeth = 4
[workpiece]
x = [0.0, 0.2]
y = [-0.05, 0.05]
{}[structure]
model = "rigid"
[simulation]
dt = 2.0e-4
[machine]
units = "m"
top_z = 0.0
)",
                                        model));
    char error[512] = "";
    dexelmill_handle* h = dexelmill_open(file.path.c_str(), error, sizeof error);
    ASSERT_NE(h, nullptr) << error;
    dexelmill_input in{};
    dexelmill_output o{};
    in.rpm = -2000.0;  // clockwise (M3), as the machine turns it
    in.on = 1;
    in.z_cmd = -0.005;
    std::uint32_t flags = 0;
    bool cut_on_arc = false;
    for (int j = 0; j <= 5000; ++j) {  // at 50 mm/s in from -x, then 20 mm on a 40 mm radius
      const double t = j * 2e-4, s = 0.05 * t;
      const Vec2 u = entry_then_arc(s);
      in.x_cmd = u.x;
      in.y_cmd = u.y;
      dexelmill_update(h, &in, &o);
      flags |= o.flag_bits;
      cut_on_arc = cut_on_arc || (s > 0.035 && o.chip > 0.0);
    }
    if (*model == 0) {
      EXPECT_EQ(flags & flag::halting, 0u) << "auto";
      EXPECT_TRUE(cut_on_arc);
    } else {
      EXPECT_NE(flags & flag::path_not_representable, 0u) << "single";
    }
    dexelmill_close(h);
  }
}

// The HAL component's stability table is computed beside the servo loop from dexelmill_open on:
// the loop runs without it (no table: critical depth 0) until it is ready, then adopts it; the
// table is the one stability_table gives (the controller's critical depth equal, ==), and the note
// says how long it took. Closing before it is ready cancels it.
TEST(CApi, TheStabilityTableIsComputedBesideTheServoLoop) {
  const std::string file = DEXELMILL_SOURCE_DIR "/adapters/linuxcnc/hil.toml";
  char error[512] = "";
  dexelmill_handle* h = dexelmill_open(file.c_str(), error, sizeof error);
  ASSERT_NE(h, nullptr) << error;
  dexelmill_input in{};
  dexelmill_output o{};
  in.x_cmd = -50.0;  // mm: beside the block, not cutting
  in.rpm = -600.0;  // clockwise (M3)
  in.rpm_programmed = 600.0;
  in.on = 1;
  for (int n = 0; n < 600000 && !o.ctl_table_ready; ++n) {  // 600 s of 1 ms cycles at the most
    ASSERT_EQ(dexelmill_update(h, &in, &o), 0);
    if (!o.ctl_table_ready) {
      EXPECT_EQ(o.ctl_critical_depth, 0.0) << "no table yet";
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  }
  ASSERT_EQ(o.ctl_table_ready, 1);
  EXPECT_EQ(dexelmill_control_ready(h), 1);
  const std::string note = dexelmill_control_note(h);
  EXPECT_NE(note.find("computed in"), std::string::npos) << note;
  Scenario sc = load_scenario(file);
  Controller reference(sc.control, analysis::stability_table(sc, nullptr, 2), Tool::compile(sc.model.tool));
  EXPECT_GT(o.ctl_critical_depth, 0.0);
  EXPECT_EQ(o.ctl_critical_depth, reference.critical_depth_at(600.0));
  dexelmill_close(h);
  // Opened and closed at once: the computation is cancelled, the close returns.
  dexelmill_handle* quick = dexelmill_open(file.c_str(), error, sizeof error);
  ASSERT_NE(quick, nullptr) << error;
  dexelmill_close(quick);
}


// In the loop, the lobes of the engagement cut (issue 27 item 4): examples/finishing_pass.toml
// through the C API as the HAL component drives it. The pass chatters; the controller asks for its
// engagement's table, the worker beside the loop computes it (the loop waits a millisecond per
// cycle meanwhile, as a real servo thread would run on), and the override goes to a speed sdm
// calls stable for the pass (the slot's table at load has none for 15 mm).
TEST(CApi, TheLoopGetsTheTableOfTheEngagementItCuts) {
  if (access("/usr/bin/rs274", X_OK) != 0) GTEST_SKIP() << "rs274 (linuxcnc-uspace) not installed";
#if defined(__SANITIZE_ADDRESS__)
  // Under AddressSanitizer the tables of 201 speeds took minutes: the scenario with 41 (the checks
  // below do not depend on the grid).
  const std::string example = DEXELMILL_SOURCE_DIR "/examples/finishing_pass.toml";
  std::string text;
  {
    std::ifstream in_file(example);
    text.assign(std::istreambuf_iterator<char>(in_file), std::istreambuf_iterator<char>());
  }
  const std::string relative = "gcode = \"gcode/finishing_pass.ngc\"";
  ASSERT_NE(text.find(relative), std::string::npos);
  text.replace(text.find(relative), relative.size(),
               "gcode = \"" DEXELMILL_SOURCE_DIR "/examples/gcode/finishing_pass.ngc\"");
  const TempScenario temp(text + "\n[control]\nspeeds = 41\n");
  const std::string file = temp.path;
#else
  const std::string file = DEXELMILL_SOURCE_DIR "/examples/finishing_pass.toml";
#endif
  char error[512] = "";
  dexelmill_handle* h = dexelmill_open(file.c_str(), error, sizeof error);
  ASSERT_NE(h, nullptr) << error;
  dexelmill_input in{};
  dexelmill_output o{};
  in.x_cmd = -10.0;  // mm, beside the block
  in.y_cmd = 5.4;
  in.z_cmd = -15.0;
  in.rpm = 7000.0;  // counter-clockwise (M4)
  in.rpm_programmed = 7000.0;
  in.on = 1;
  for (int n = 0; n < 600000 && !o.ctl_table_ready; ++n) {  // the slot's table first (seconds)
    ASSERT_EQ(dexelmill_update(h, &in, &o), 0);
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  ASSERT_EQ(o.ctl_table_ready, 1);
  const double cycle = dexelmill_cycle_time(h);
  bool flagged = false;
  int waited = 0;
  for (int n = 0; n < 250000 && o.ctl_override == 1.0; ++n) {  // 5 s of the pass at 10 mm/s
    in.x_cmd = -10.0 + 10.0 * n * cycle;
    in.rpm = 7000.0 * o.ctl_override;
    ASSERT_LE(dexelmill_update(h, &in, &o), 1);
    flagged = flagged || o.chatter_on;
    if (o.chatter_on && waited < 60000) {  // the worker computes the engagement's table meanwhile
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
      ++waited;
    }
  }
  dexelmill_close(h);
  ASSERT_TRUE(flagged);
  ASSERT_NE(o.ctl_override, 1.0) << "the spindle was never moved";
  const double rpm = 7000.0 * o.ctl_override;
  const Scenario sc = load_scenario(file);
  const StabilityProblem problem = sc.straight_cut();
  const analysis::Engagement pass{-0.5 * std::numbers::pi, std::asin(-0.9), 0.0};
  EXPECT_LT(analysis::sdm_spectral_radius(problem, rpm, 0.015 * (1.0 + sc.control.margin),
                                          analysis::sdm_default_intervals(problem, rpm), nullptr, &pass),
            1.0)
      << rpm << " rev/min";
  std::printf("in the loop: 7000 -> %.0f rev/min after waiting %d ms for the engagement's table\n", rpm, waited);
}

namespace {
unsigned vr_of(const char* name) {
  for (const fmu::Variable& v : fmu::variables()) {
    if (v.name == name) return v.vr;
  }
  ADD_FAILURE() << name;
  return 0;
}
}  // namespace

// The FMU's inputs command the path: with workpiece.model = "auto" (a plain rectangle) it follows
// any path (the general workpiece), as the HAL component does: in from -x, then an arc that the
// paper's field would refuse; with "single" the arc halts (path_not_representable).
TEST(Fmu, AutoFollowsAnyPathTheImporterCommands) {
  for (const char* model : {"", "model = \"single\"\n"}) {
    const TempScenario file(fmu_slot_scenario("", model));
    fmu::Instance fmu("auto", "/nonexistent/", nullptr, nullptr);
    ASSERT_EQ(fmu.set_string(vr_of("scenario_file"), file.path.c_str()), fmu::Status::ok);
    ASSERT_EQ(fmu.enter_initialization(), fmu::Status::ok);
    ASSERT_EQ(fmu.exit_initialization(), fmu::Status::ok);
    int flags = 0;
    bool cut_on_arc = false;
    for (int j = 1; j <= 5000; ++j) {  // at 50 mm/s in from -x, then 20 mm on a 40 mm radius
      const double t = j * 2e-4, s = 0.05 * t;
      const Vec2 u = entry_then_arc(s);
      fmu.set_real(vr_of("u_x"), u.x);
      fmu.set_real(vr_of("u_y"), u.y);
      fmu.do_step(t - 2e-4, 2e-4);
      int f = 0;
      double chip = 0.0;
      fmu.get_integer(vr_of("flags"), f);
      fmu.get_real(vr_of("chip_max"), chip);
      flags |= f;
      cut_on_arc = cut_on_arc || (s > 0.035 && chip > 0.0);
    }
    if (*model == 0) {
      EXPECT_EQ(static_cast<std::uint32_t>(flags) & flag::halting, 0u) << "auto";
      EXPECT_TRUE(cut_on_arc);
    } else {
      EXPECT_NE(static_cast<std::uint32_t>(flags) & flag::path_not_representable, 0u) << "single";
    }
  }
}

// One sign of the spindle speed in every interface (> 0 counter-clockwise seen from +z, < 0
// clockwise): a clockwise scenario in the FMU cuts at a negative speed - the same force as the C
// API's clockwise cut of the same slot (mirror-symmetric full slot: fx equal, fy opposite to the
// counter-clockwise one) - and halts with spindle_reversed at a positive one.
TEST(Fmu, TheSpindleSpeedIsSignedAsInEveryInterface) {

  const auto run_fmu = [&](const char* direction, double rpm, int* flags) {
    const TempScenario file(fmu_slot_scenario(fmt::format("direction = \"{}\"\n", direction), ""));
    fmu::Instance fmu("sign", "/nonexistent/", nullptr, nullptr);
    EXPECT_EQ(fmu.set_string(vr_of("scenario_file"), file.path.c_str()), fmu::Status::ok);
    EXPECT_EQ(fmu.enter_initialization(), fmu::Status::ok);
    EXPECT_EQ(fmu.exit_initialization(), fmu::Status::ok);
    double fx = 0.0, fy = 0.0;
    *flags = 0;
    for (int j = 1; j <= 1500; ++j) {  // 0.3 s at 20 mm/s: 6 mm into the slot
      const double t = j * 2e-4;
      fmu.set_real(vr_of("u_x"), -0.012 + 0.02 * t);
      fmu.set_real(vr_of("spindle_rpm"), rpm);
      fmu.do_step(t - 2e-4, 2e-4);
      int f = 0;
      fmu.get_integer(vr_of("flags"), f);
      *flags |= f;
    }
    fmu.get_real(vr_of("fx"), fx);
    fmu.get_real(vr_of("fy"), fy);
    return Vec2{fx, fy};
  };
  int flags_ccw = 0, flags_cw = 0, flags_wrong = 0;
  const Vec2 ccw = run_fmu("ccw", 2000.0, &flags_ccw);
  const Vec2 cw = run_fmu("cw", -2000.0, &flags_cw);
  run_fmu("cw", 2000.0, &flags_wrong);
  EXPECT_EQ(static_cast<std::uint32_t>(flags_ccw) & flag::halting, 0u);
  EXPECT_EQ(static_cast<std::uint32_t>(flags_cw) & flag::halting, 0u);
  EXPECT_NE(static_cast<std::uint32_t>(flags_wrong) & flag::spindle_reversed, 0u);
  ASSERT_GT(std::abs(ccw.x) + std::abs(ccw.y), 1.0);  // it cuts (N)
  // Mirror images at y = 0 (the frames are mirrored exactly): to rounding of the forces (1e-9 N).
  EXPECT_NEAR(cw.x, ccw.x, 1e-9);
  EXPECT_NEAR(cw.y, -ccw.y, 1e-9);
}
