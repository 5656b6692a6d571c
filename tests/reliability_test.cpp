// Regression tests of issue 13: what the model cannot do is refused with a message naming the key;
// every write is checked; work and memory are bounded. Each test is one defect as it was found.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <sys/mount.h>
#include <unistd.h>

#include "cli_util.hpp"
#include "dexelmill/analysis/output.hpp"

using namespace dexelmill::test;

namespace {
const std::string kTable1 = std::string(DEXELMILL_EXAMPLES) + "/table1.toml";
const std::string kTable1N4 = std::string(DEXELMILL_EXAMPLES) + "/table1_n4.toml";
const std::string kTable2 = std::string(DEXELMILL_EXAMPLES) + "/table2.toml";

bool contains(const std::string& text, const std::string& what) { return text.find(what) != std::string::npos; }
}  // namespace

// Item 1: paths the one-interval model cannot represent gave kN forces without a word.
TEST(Reliability, PathsTheModelCannotRepresentAreRefused) {
  const std::string out = temp_dir("refuse");
  struct Case {
    std::string sets, key;
  };
  const Case cases[] = {
      {"--set 'path.start=[0.005,0.0]'", "path.start"},                       // inside the block
      {"--set 'path.start=[0.1,-0.07]' --set path.direction_deg=90", "path.direction_deg"},
      {"--set path.direction_deg=45", "path.direction_deg"},
      {"--set 'path.start=[0.21,0.0]' --set path.direction_deg=180", "path.start"},  // from the far end
      {"--set 'path.start=[0.21,0.0]' --set path.feed=-0.01", "path.start"},
  };
  // The single-interval field (the paper's model) refuses them; the general workpiece (the
  // default for them, tests/general_test.cpp) follows them.
  for (const Case& c : cases) {
    const Command r = run_cli("run " + kTable1N4 + " --set workpiece.model=single " + c.sets + " --no-plot --out " + out);
    EXPECT_EQ(r.status, 2) << c.sets << "\n" << r.output;
    EXPECT_TRUE(contains(r.output, c.key)) << c.sets << "\n" << r.output;
    EXPECT_FALSE(std::filesystem::exists(out + "/summary.json")) << c.sets;
  }
  // A tool past the far end, moving away, is in air: accepted, and it cuts nothing (it used to
  // report -74 kN).
  const Command away = run_cli("run " + kTable1 + " --set 'path.start=[0.5,0.0]' --no-plot --out " + out);
  ASSERT_EQ(away.status, 0) << away.output;
  const auto j = nlohmann::json::parse(read(out + "/summary.json"));
  EXPECT_EQ(j["fx_min_n"].get<double>(), 0.0);
  EXPECT_EQ(j["fx_max_n"].get<double>(), 0.0);
  EXPECT_EQ(j["fy_max_n"].get<double>(), 0.0);
  EXPECT_EQ(j["dexels_final"], j["dexels_initial"]);
}

// Item 6: direction_deg = 360 is +x, the same cut as 0 (the means were null).
TEST(Reliability, Direction360IsPlusX) {
  const std::string out = temp_dir("dir360");
  const Command r = run_cli("run " + kTable1N4 + " --set path.direction_deg=360 --no-plot --out " + out);
  ASSERT_EQ(r.status, 0) << r.output;
  const auto j = nlohmann::json::parse(read(out + "/summary.json"));
  ASSERT_FALSE(j["fx_mean_n"].is_null());
  EXPECT_NEAR(j["fx_mean_n"].get<double>(), -45.0, 0.225);  // the +x slot, 0.5 %
}

// Item 2: a standing spindle with a depth of cut grew its chip with the distance fed.
TEST(Reliability, AStandingSpindleInMaterialIsFlaggedAndCutsNothing) {
  const std::string out = temp_dir("rpm0");
  const Command r = run_cli("run " + kTable1 + " --set spindle.rpm=0 --no-plot --out " + out);
  ASSERT_EQ(r.status, 2) << r.output;  // a halt, as every halt: the results are written, the run refused
  EXPECT_TRUE(contains(r.output, "WARNING: spindle_stopped_in_material")) << r.output;
  EXPECT_TRUE(contains(r.output, "error: the model cannot follow this programme from t = ")) << r.output;
  const auto j = nlohmann::json::parse(read(out + "/summary.json"));
  EXPECT_EQ(j["flags"], nlohmann::json::array({"spindle_stopped_in_material"}));
  EXPECT_EQ(j["fx_min_n"].get<double>(), 0.0);
  EXPECT_EQ(j["fy_min_n"].get<double>(), 0.0);
  EXPECT_EQ(j["dexels_final"], j["dexels_initial"]);  // with substeps it used to fill the field
}

// Item 6: a step that turns by more than a tooth pitch is a visible warning (teeth = 32 at
// 2000 rpm gave a mean Fx of -73.9 N where -45 N is right).
TEST(Reliability, StepExceedingThePitchIsAWarningLine) {
  const std::string out = temp_dir("pitch");
  const Command r = run_cli("run " + kTable1 + " --set tool.teeth=32 --no-plot --out " + out);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "WARNING: step_exceeds_pitch")) << r.output;
}

// Item 3: a write that fails is an error naming the path, never "wrote ..." with exit 0.
TEST(Reliability, AFailedWriteIsAnErrorNamingThePath) {
  const std::string out = temp_dir("dir_in_the_way");
  std::filesystem::create_directories(out + "/summary.json");
  const Command r = run_cli("run " + kTable1 + " --no-plot --out " + out);
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_TRUE(contains(r.output, out + "/summary.json")) << r.output;
  EXPECT_FALSE(contains(r.output, "wrote ")) << r.output;

  // --out is a file: a clear message, not the library's exception text.
  const std::string file = temp_dir("out_is_a_file");
  std::ofstream(file) << "x";
  const Command f = run_cli("run " + kTable1 + " --no-plot --out " + file);
  EXPECT_EQ(f.status, 1) << f.output;
  EXPECT_TRUE(contains(f.output, "error: cannot")) << f.output;
  EXPECT_TRUE(contains(f.output, file)) << f.output;
  EXPECT_FALSE(contains(f.output, "filesystem error")) << f.output;
}

// Item 3: a full disk left a 0-byte summary.json, printed "wrote ..." and exited 0. A 64 kB
// tmpfs holds the directory but not the 1500-row time series. Needs root (mount); skipped
// otherwise.
TEST(Reliability, AFullDiskIsAnErrorAndLeavesNoHalfFile) {
  const std::string out = temp_dir("full_disk");
  std::filesystem::create_directories(out);
  if (geteuid() != 0 || mount("tmpfs", out.c_str(), "tmpfs", 0, "size=64k") != 0) {
    GTEST_SKIP() << "needs root to mount a small tmpfs";
  }
  const Command r = run_cli("run " + kTable1 + " --no-plot --out " + out);
  const bool summary = std::filesystem::exists(out + "/summary.json");
  std::size_t temporaries = 0;
  for (const auto& e : std::filesystem::directory_iterator(out)) {
    temporaries += e.path().filename().string().ends_with(".tmp") ? 1 : 0;
  }
  umount(out.c_str());
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_TRUE(contains(r.output, "No space left on device")) << r.output;
  EXPECT_TRUE(contains(r.output, "timeseries.csv")) << r.output;
  EXPECT_FALSE(summary);
  EXPECT_EQ(temporaries, 0u);
}

// Item 3: two runs on the same --out mixed their rows; the second is now refused while the first
// holds the directory.
TEST(Reliability, OneProcessPerOutputDirectory) {
  const std::string out = temp_dir("locked");
  const dexelmill::analysis::OutputDir held(out);  // as a running dexelmill holds it
  const Command r = run_cli("run " + kTable1 + " --no-plot --out " + out);
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_TRUE(contains(r.output, "in use by another dexelmill (pid " + std::to_string(getpid()) + ")")) << r.output;
  EXPECT_FALSE(std::filesystem::exists(out + "/timeseries.csv"));
}

// Items 4 and 5: replay of a record with rpm = inf looped without end (4 GB in 70 s); 1e300 and
// NaN in the chatter column were converted to int (undefined behaviour).
TEST(Reliability, ReplayChecksEveryValueOfTheRecord) {
  const std::string dir = temp_dir("replay");
  std::filesystem::create_directories(dir);
  const std::string header = "sample,t_s,u_x_m,u_y_m,rpm,depth_m,fx_n,fy_n,x_fb_mm,y_fb_mm,chatter,chatter_frequency_rad_s,exec_time_ns,period_ns\n";
  struct Case {
    std::string row, column;
  };
  const Case cases[] = {
      {"1,0.001,-0.01,0.0,inf,0.01,0,0,0,0,0,0,0,0", "rpm"},
      {"1,0.001,-0.01,0.0,600,0.01,0,0,0,0,1e300,0,0,0", "chatter"},
      {"1,0.001,-0.01,0.0,600,0.01,0,0,0,0,nan,0,0,0", "chatter"},
      {"1,0.001,nan,0.0,600,0.01,0,0,0,0,0,0,0,0", "u_x_m"},
      {"1,0.001,-0.01,0.0,600,2.5,0,0,0,0,0,0,0,0", "depth_m"},
      {"1,0.001,-0.01,0.0,600x,0.01,0,0,0,0,0,0,0,0", "rpm"},
  };
  for (const Case& c : cases) {
    std::ofstream(dir + "/servo.csv") << header << c.row << "\n";
    const Command r = run_cli("replay " + dir + "/servo.csv " + std::string(DEXELMILL_SOURCE_DIR) +
                              "/adapters/linuxcnc/hil.toml --out " + dir);
    EXPECT_EQ(r.status, 2) << c.row << "\n" << r.output;
    EXPECT_TRUE(contains(r.output, "servo.csv:2: " + c.column)) << c.row << "\n" << r.output;
  }
}

// Items 4 and 5: speeds that made lobes run for hours or convert inf to int.
TEST(Reliability, LobeSpeedsAndResolutionAreBounded) {
  const std::string out = temp_dir("lobes_bounds");
  for (const char* rpm : {"1e-3:1e-3:1", "4.9e-324:4.9e-324:1", "1:100:1", "100:200000:100", "100:200:0"}) {
    const Command r = run_cli("lobes " + kTable2 + " --rpm " + rpm + " --no-plot --out " + out);
    EXPECT_EQ(r.status, 2) << rpm << "\n" << r.output;
    EXPECT_TRUE(contains(r.output, "--rpm")) << r.output;
  }
  const Command m = run_cli("lobes " + kTable2 + " --rpm 600:600:1 --method sdm --sdm-intervals 2000 --no-plot --out " + out);
  EXPECT_NE(m.status, 0) << m.output;
  EXPECT_TRUE(contains(m.output, "--sdm-intervals")) << m.output;
  // Work is estimated before it starts: 9991 time-domain speeds take several minutes.
  const Command w = run_cli("lobes " + kTable2 + " --rpm 10:10000:1 --method time-domain --max-minutes 1 --no-plot --out " + out);
  EXPECT_EQ(w.status, 2) << w.output;
  EXPECT_TRUE(contains(w.output, "estimated to take about")) << w.output;
  EXPECT_TRUE(contains(w.output, "--max-minutes")) << w.output;
  // 9991 speeds by zoa took about 2 hours (every speed against every curve segment); now each
  // segment visits only the speeds it spans. ctest's time limit is the bound here.
  const Command z = run_cli("lobes " + kTable2 + " --rpm 10:10000:1 --method zoa --no-plot --out " + out);
  ASSERT_EQ(z.status, 0) << z.output;
  const std::string csv = read(out + "/lobes.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 9991);
}

// Item 4: memory estimated before the run (duration 1e4 s at dt 1e-4 headed for 10 GB; a
// capacity of 67108864 dexels took 10 GB).
TEST(Reliability, MemoryIsEstimatedBeforeTheRun) {
  const std::string out = temp_dir("memory");
  const Command r = run_cli("run " + kTable1 + " --set simulation.duration=1e4 --set simulation.dt=1e-4 --no-plot --out " + out);
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_TRUE(contains(r.output, "GB in memory")) << r.output;
  EXPECT_TRUE(contains(r.output, "simulation.duration")) << r.output;
  const Command c = run_cli("run " + kTable1 + " --set workpiece.capacity=67108864 --no-plot --out " + out);
  EXPECT_EQ(c.status, 2) << c.output;
  EXPECT_TRUE(contains(c.output, "workpiece.capacity")) << c.output;
}

// Item 6: small ones.
TEST(Reliability, SmallOnes) {
  const std::string out = temp_dir("small");
  // rt --cycle 10us was refused with "allowed 10us to 100ms".
  const Command rt = run_cli("rt " + kTable1 + " --cycle 10us --duration 2ms --no-plot --out " + out);
  EXPECT_TRUE(rt.status == 0 || rt.status == 3) << rt.output;  // 3: a missed deadline, not a refusal
  // --set with an embedded newline silently dropped the rest.
  const Command nl = run_cli("run " + kTable1 + " --set \"$(printf 'spindle.rpm=100\\nsimulation.dt=1')\" --no-plot --out " + out);
  EXPECT_EQ(nl.status, 2) << nl.output;
  EXPECT_TRUE(contains(nl.output, "control character")) << nl.output;
}
