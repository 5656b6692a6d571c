// The command-line program end to end.
#include <gtest/gtest.h>

#include <cstring>

#include <map>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "cli_util.hpp"
#include "dexelmill/config/scenario.hpp"
#include "dexelmill/simulator.hpp"

using namespace dexelmill::test;

TEST(Cli, RunWritesTimeseriesAndSummary) {
  const std::string out = temp_dir("run");
  const Command c = run_cli(std::string("run ") + DEXELMILL_EXAMPLES + "/table1_n4.toml --no-plot --out " + out);
  ASSERT_EQ(c.status, 0) << c.output;
  const std::string csv = read(out + "/timeseries.csv");
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "t_s,u_x_m,u_y_m,x_m,y_m,fx_n,fy_n,torque_nm,dexels,cutting_dexels,chip_max_m,fz_n,chatter,"
            "chatter_growth_per_s,depth_m");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 1501);  // header, t = 0 .. 1.5 s
  const auto j = nlohmann::json::parse(read(out + "/summary.json"));
  for (const char* key : {"steps", "simulated_time_s", "cpu_time_s", "rtf", "dexels_initial",
                          "dexels_final", "fx_min_n", "fx_max_n", "fx_mean_n", "fy_min_n",
                          "fy_max_n", "fy_mean_n", "flags", "state_bytes"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_EQ(j["steps"], 1500);
  EXPECT_NEAR(j["fx_mean_n"].get<double>(), -45.0, 0.225);  // material-removal relation, 0.5 %
  EXPECT_NEAR(j["fy_mean_n"].get<double>(), -75.0, 0.375);
  EXPECT_EQ(j["dexels_initial"], 200);
}

TEST(Cli, SetOverridesAKey) {
  const std::string out = temp_dir("set");
  const Command c = run_cli(std::string("run ") + DEXELMILL_EXAMPLES +
                            "/table1.toml --no-plot --set simulation.duration=0.1 --set simulation.scheme=paper --out " + out);
  ASSERT_EQ(c.status, 0) << c.output;
  const auto j = nlohmann::json::parse(read(out + "/summary.json"));
  EXPECT_EQ(j["steps"], 100);
  EXPECT_EQ(j["scheme"], "paper");
}

TEST(Cli, BadScenarioFailsWithTheKeyNamed) {
  const std::string dir = temp_dir("bad");
  std::filesystem::create_directories(dir);
  std::ofstream(dir + "/bad.toml") << "[tool]\nradius = -1\n";
  const Command c = run_cli("run " + dir + "/bad.toml --out " + dir);
  EXPECT_EQ(c.status, 2);
  EXPECT_NE(c.output.find("tool.radius = -1 is out of range"), std::string::npos) << c.output;
  const Command bad_set = run_cli(std::string("run ") + DEXELMILL_EXAMPLES + "/table1.toml --set tool.teeth=0 --out " + dir);
  EXPECT_EQ(bad_set.status, 2);
  EXPECT_NE(bad_set.output.find("tool.teeth = 0"), std::string::npos) << bad_set.output;
  const Command missing = run_cli("run /nonexistent.toml");
  EXPECT_NE(missing.status, 0);
  EXPECT_NE(missing.output.find("nonexistent.toml"), std::string::npos);
}

TEST(Cli, ValidateControlWritesACasesScenarioAndRefusesAnUnknownCase) {
  // --write: the case's scenario file, which reads back as a scenario with the matrix's tool.
  const std::string dir = temp_dir("control_cases");
  const Command w = run_cli("validate control --cases 2 --only c01 --write " + dir);
  ASSERT_EQ(w.status, 0) << w.output;
  const dexelmill::Scenario sc = dexelmill::load_scenario(dir + "/c01.toml");
  EXPECT_DOUBLE_EQ(sc.model.tool.radius, 0.006);
  EXPECT_FALSE(std::filesystem::exists(dir + "/c00.toml"));
  const Command bad = run_cli("validate control --cases 2 --only c02 --write " + dir);
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.output.find("--only c02: no such case; the matrix's first 2 cases are c00 to c01"), std::string::npos)
      << bad.output;
}

TEST(Cli, ValidateStaticWritesReport) {
  const std::string out = temp_dir("validate");
  const Command c = run_cli("validate static --rpm-step 2000 --no-plot --out " + out);
  ASSERT_EQ(c.status, 0) << c.output;
  const auto j = nlohmann::json::parse(read(out + "/static.json"));
  ASSERT_EQ(j["eq14"].size(), 3u);
  for (const auto& e : j["eq14"]) {
    // `instant` (chords with the end-point chip) sees the chord's sagitta (55 um at 12 deg per
    // step) as extra chip and is not held to the 1 % of the paper and arc schemes.
    if (e["scheme"] == "instant") continue;
    EXPECT_NEAR(e["fx_n"].get<double>(), -180.0, 1.8) << e["scheme"];  // 1 %
    EXPECT_NEAR(e["fy_n"].get<double>(), -300.0, 3.0) << e["scheme"];
  }
  EXPECT_EQ(j["cases"].size(), 27u);  // 9 cases x 3 schemes
  EXPECT_NE(read(out + "/report.md").find("Fig. 9"), std::string::npos);
}

// dexelmill validate paths: every case below its bound (the bounds are the issue's: 0.5 % for the
// turned slot force, the arcs' torque balance and the areas against shapely, 2 % for partial
// immersion and the per-segment torque), the report and the programmes' runs written.
TEST(Cli, ValidatePathsPasses) {
  if (access("/usr/bin/rs274", X_OK) != 0) GTEST_SKIP() << "rs274 (linuxcnc-uspace) not installed";
  const std::string out = temp_dir("validate_paths");
  const Command c = run_cli("validate paths --no-plot --out " + out);
  ASSERT_EQ(c.status, 0) << c.output;
  const auto j = nlohmann::json::parse(read(out + "/paths.json"));
  ASSERT_TRUE(j["pass"].get<bool>());
  std::map<std::string, int> groups;
  for (const auto& k : j["cases"]) {
    ++groups[k["group"].get<std::string>()];
    EXPECT_LT(k["error_percent"].get<double>(), k["bound_percent"].get<double>()) << k["id"];
  }
  EXPECT_EQ(groups["directions"], 12);
  EXPECT_EQ(groups["immersion"], 32);
  EXPECT_EQ(groups["arcs"], 2);
  EXPECT_EQ(groups["programmes"], 4);
  EXPECT_EQ(groups["solid"], 6);  // examples/solid/*.ngc (a ball nose among them): volumes against tools/solid_reference.py
  EXPECT_TRUE(std::filesystem::exists(out + "/solid_helix_pocket/reference.json"));
  EXPECT_TRUE(std::filesystem::exists(out + "/pocket/reference.json"));
  EXPECT_NE(read(out + "/report.md").find("pocket_area"), std::string::npos);
}

// A run on a solid block writes its height map (NumPy .npy: float32 (ny, nx), the geometry in
// summary.json) and draws its three plots at once (forces, workpiece, height map). A 2 mm plunge
// at the block's centre: the cells under the disc are 2 mm deep (within a cell's sampling: the
// deepest is the plunge's depth to 1 um), the rest at the top.
TEST(Cli, RunOnASolidBlockWritesAndDrawsItsHeightMap) {
  if (access("/usr/bin/rs274", X_OK) != 0) GTEST_SKIP() << "rs274 (linuxcnc-uspace) not installed";
  const std::string dir = temp_dir("height_map");
  std::filesystem::create_directories(dir);
  std::ofstream(dir + "/plunge.ngc") << "G21 G90 G94\nS3000 M3\nG0 X10 Y10 Z1\nG1 Z-2 F120\nG0 Z1\nM5\nM2\n";
  std::ofstream(dir + "/block.toml") << R"([tool]
radius = 0.003
teeth = 2
[workpiece]
outline = [[0.0, 0.0], [0.02, 0.0], [0.02, 0.02], [0.0, 0.02]]
z = [-0.005, 0.0]
[structure]
model = "rigid"
[simulation]
dt = 2.0e-4
[path]
gcode = "plunge.ngc"
)";
  const Command c = run_cli("run " + dir + "/block.toml --out " + dir + "/out");
  ASSERT_EQ(c.status, 0) << c.output;
  for (const char* png : {"forces.png", "height_map.png"}) {
    EXPECT_TRUE(std::filesystem::exists(dir + "/out/" + png)) << png << "\n" << c.output;
  }
  // The block's picture is its height map, not the top layer's dexels.
  EXPECT_FALSE(std::filesystem::exists(dir + "/out/workpiece.png")) << c.output;
  const auto j = nlohmann::json::parse(read(dir + "/out/summary.json"))["height_map"];
  const int nx = j["nx"].get<int>(), ny = j["ny"].get<int>();
  EXPECT_EQ(nx, 334);  // 20 mm / (3 mm / 50)
  EXPECT_EQ(ny, 334);
  const std::string npy = read(dir + "/out/height_map.npy");
  ASSERT_GE(npy.size(), 10u);
  EXPECT_EQ(npy.substr(0, 6), "\x93NUMPY");
  const std::size_t header = 10 + static_cast<unsigned char>(npy[8]) + 256 * static_cast<unsigned char>(npy[9]);
  EXPECT_EQ(header % 64, 0u);
  ASSERT_EQ(npy.size(), header + 4u * static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny));
  float lowest = 1.0f, highest = -1.0f;
  for (std::size_t k = 0; k < static_cast<std::size_t>(nx) * ny; ++k) {
    float z = 0.0f;
    std::memcpy(&z, npy.data() + header + 4 * k, 4);
    if (z <= -0.005f + 1e-9f) continue;  // no material: the last row and column lie past the outline
    lowest = std::min(lowest, z);
    highest = std::max(highest, z);
  }
  EXPECT_NEAR(lowest, -0.002, 1e-6);
  EXPECT_EQ(highest, 0.0f);
}

TEST(Cli, LobesWritesTheCsv) {
  const std::string out = temp_dir("lobes");
  const Command c = run_cli(std::string("lobes ") + DEXELMILL_EXAMPLES + "/table2.toml --rpm 500:700:100 --method zoa --no-plot --out " + out);
  ASSERT_EQ(c.status, 0) << c.output;
  const std::string csv = read(out + "/lobes.csv");
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "rpm,critical_depth_m,chatter_frequency_rad_s,method");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 4);
  const Command bad = run_cli(std::string("lobes ") + DEXELMILL_EXAMPLES + "/table1.toml --rpm 500:700:100 --no-plot --out " + out);
  EXPECT_EQ(bad.status, 2);  // a rigid structure has no lobes
  EXPECT_NE(bad.output.find("flexible structure"), std::string::npos) << bad.output;
  const Command range = run_cli(std::string("lobes ") + DEXELMILL_EXAMPLES + "/table2.toml --rpm 700:500:100 --no-plot --out " + out);
  EXPECT_EQ(range.status, 2);
  EXPECT_NE(range.output.find("--rpm 700:500:100"), std::string::npos) << range.output;
}

TEST(Cli, RunReportsChatterForAFlexibleTool) {
  const std::string out = temp_dir("chatter");
  const Command c = run_cli(std::string("run ") + DEXELMILL_EXAMPLES + "/table2.toml --set cutting.depth=0.03 --no-plot --out " + out);
  ASSERT_EQ(c.status, 0) << c.output;
  const auto j = nlohmann::json::parse(read(out + "/summary.json"));
  EXPECT_EQ(j["stable"], false);
  EXPECT_NEAR(j["chatter_frequency_rad_s"].get<double>(), 530.0, 0.05 * 530.0);
  EXPECT_GT(j["out_of_cut_fraction"].get<double>(), 0.1);
}

TEST(Cli, BenchRtfWritesEveryCell) {
  const std::string out = temp_dir("rtf");
  const Command c = run_cli("bench rtf --duration 0.05 --no-baseline --no-plot --out " + out);
  ASSERT_EQ(c.status, 0) << c.output;
  const auto j = nlohmann::json::parse(read(out + "/rtf.json"));
  EXPECT_EQ(j["cells"].size(), 28u);
  const std::string report = read(out + "/report.md");
  EXPECT_NE(report.find("| 10 | 0.2 | 100 |"), std::string::npos);
  // Each cell also on the general workpiece: timed where the feed per tooth (0.02 m/s at the
  // cell's speed and teeth) is within its 20 % of the radius (kMaxFeedPerToothOfRadius), refused
  // as halting (and not timed) where it is not: N = 2 at 100 and 200 rpm, 6 and 3 mm of a 10 mm tool.
  const double radius = dexelmill::table1_scenario().model.tool.radius;
  int halted = 0;
  for (const auto& cell : j["cells"]) {
    const double fz = 0.02 * 60.0 / (cell["rpm"].get<double>() * cell["teeth"].get<int>());
    if (fz > dexelmill::kMaxFeedPerToothOfRadius * radius) {
      ++halted;
      EXPECT_EQ(cell["general_halted"], "feed_per_tooth_too_large") << cell.dump();
      EXPECT_EQ(cell["general_rtf"], 0.0) << cell.dump();
    } else {
      EXPECT_EQ(cell["general_halted"], "") << cell.dump();
      EXPECT_GT(cell["general_rtf"].get<double>(), 0.0) << cell.dump();
      EXPECT_DOUBLE_EQ(cell["general_ratio"].get<double>(), cell["general_rtf"].get<double>() / cell["rtf"].get<double>());
    }
  }
  EXPECT_EQ(halted, 4);
  // docs/performance.md's table is the one the command prints: the same columns.
  const std::string header = report.substr(report.find("| N | dt (ms)"), report.find('\n', report.find("| N | dt (ms)")) -
                                                                            report.find("| N | dt (ms)"));
  EXPECT_NE(read(std::string(DEXELMILL_SOURCE_DIR) + "/docs/performance.md").find(header), std::string::npos) << header;
}

TEST(Cli, RtRunsAndReports) {
  const std::string out = temp_dir("rt");
  const Command c = run_cli(std::string("rt ") + DEXELMILL_EXAMPLES + "/table1_n4.toml --cycle 1ms --duration 200ms --no-plot --out " + out);
  ASSERT_TRUE(c.status == 0 || c.status == 3) << c.output;
  const auto j = nlohmann::json::parse(read(out + "/rt.json"));
  EXPECT_EQ(j["cycles"], 200);
  // Every cycle is in cycles.csv, and the exit status says whether any missed its deadline by
  // compute time. Whether one did depends on what else runs on the machine (ctest runs tests side
  // by side), so that count is not asserted; the median compute time of about 1 us is, against the
  // 1 ms cycle (a median ignores the odd preempted cycle).
  const std::string csv = read(out + "/cycles.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 200);
  EXPECT_LT(j["compute_s"]["median"].get<double>(), 0.5e-3);
  EXPECT_EQ(c.status == 3, j["missed_deadlines_by_compute"].get<int>() > 0);
  const Command bad = run_cli(std::string("rt ") + DEXELMILL_EXAMPLES + "/table1_n4.toml --cycle 1h --out " + out);
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.output.find("--cycle"), std::string::npos) << bad.output;
}
