#include "dexelmill/validation/dynamic_validation.hpp"

#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fmt/format.h>
#include <sstream>
#include <nlohmann/json.hpp>

#include "dexelmill/analysis/output.hpp"
#include "dexelmill/analysis/parallel.hpp"

namespace dexelmill::analysis {

namespace {

void write_lobes_csv(const std::string& path, const std::vector<LobePoint>& lobes, const std::string& method) {
  std::string text = "rpm,critical_depth_m,chatter_frequency_rad_s,method\n";
  for (const auto& p : lobes) {
    text += fmt::format("{:g},{:.9g},{:.9g},{}\n", p.rpm, p.critical_depth_m, p.chatter_frequency_rad_s, method);
  }
  write_file(path, text);
}

nlohmann::json chatter_json(const RunSummary& s) {
  return {{"stable", s.chatter.stable},
          {"decided", s.chatter.decided},
          {"reason", s.chatter.reason},
          {"chatter_frequency_rad_s", s.chatter.chatter_frequency_rad_s},
          {"out_of_cut_fraction", s.chatter.out_of_cut_fraction},
          {"growth_ratio", s.chatter.growth_ratio},
          {"nonsync_rms_m", s.chatter.nonsync_rms_m},
          {"fx_mean_n", s.fx.mean},
          {"rtf", s.rtf}};
}

}  // namespace

Scenario table2_scenario() {
  Scenario sc = table1_scenario();
  sc.source = "<built-in Table 2>";
  sc.model.tool.teeth = 10;
  sc.model.dt = 2e-4;
  sc.model.scheme = Scheme::arc;
  StructureParams& s = sc.model.structure;
  s.kind = StructureKind::sdof_x;
  s.omega0 = 500.0;
  s.damping = 0.1;
  s.stiffness = 1e7;
  s.damping_reference = DampingReference::absolute;
  s.integrator = Integrator::exact;
  s.force_hold = ForceHold::first_order;
  sc.rpm = 600.0;
  sc.feed = 0.02;
  sc.depth = 0.01;
  sc.duration = 2.0;
  return sc;
}

Scenario table2_paper_scenario() {
  Scenario sc = table2_scenario();
  sc.source = "<built-in Table 2, paper-faithful>";
  sc.model.scheme = Scheme::paper;
  sc.model.structure.integrator = Integrator::double_shot;
  sc.model.structure.force_hold = ForceHold::zero_order;
  return sc;
}

std::vector<TransientCase> validate_transient(const std::string& dir) {
  make_directories(dir);
  std::vector<TransientCase> cases;
  nlohmann::json j;
  for (const auto& [variant, base] : {std::pair{"best", table2_scenario()}, std::pair{"paper", table2_paper_scenario()}}) {
    for (double depth : {0.01, 0.03}) {
      Scenario sc = base;
      sc.depth = depth;
      const RunResult r = run(sc);
      const std::string id = fmt::format("{}_a{:.0f}mm", variant, depth * 1e3);
      make_directories(dir + "/" + id);
      write_timeseries_csv(dir + "/" + id + "/timeseries.csv", r.samples);
      cases.push_back({id, depth, r.summary});
      nlohmann::json c = chatter_json(r.summary);
      c["id"] = id;
      c["depth_m"] = depth;
      c["scheme"] = to_string(sc.model.scheme);
      c["integrator"] = to_string(sc.model.structure.integrator);
      j["cases"].push_back(c);
    }
  }
  write_file(dir + "/transient.json", j.dump(1) + "\n");
  std::ostringstream md;
  md << "# Transient cuts (paper section 3.2.2, Fig. 13 and 14)\n\n"
        "Table 2 (N = 10, 600 rpm, v_x = 0.02 m/s, SDOF in x: omega0 = 500 rad/s, D = 0.1, "
        "k0 = 1e7 N/m, dt = 0.2 ms). `best` = arc chips, exact integrator with first-order hold; "
        "`paper` = the paper's chips and its double-shot Eq. (19). Verdicts by the chatter criterion "
        "of `include/dexelmill/analysis/chatter.hpp` over the cut after full immersion.\n\n"
        "| case | depth | paper says | verdict | chatter frequency (rad/s) | out of cut | mean Fx (N) |\n"
        "|---|---|---|---|---|---|---|\n";
  for (const auto& c : cases) {
    const bool chatter_expected = c.depth > 0.02;
    md << fmt::format("| {} | {:.0f} mm | {} | {} ({}) | {} | {:.1f} % | {:.1f} |\n", c.id, c.depth * 1e3,
                      chatter_expected ? "unstable, ~530 rad/s, tool leaves the cut" : "stable, constant Fx",
                      c.summary.chatter.stable ? "stable" : "unstable", c.summary.chatter.reason,
                      c.summary.chatter.stable ? std::string("-") : fmt::format("{:.0f}", c.summary.chatter.chatter_frequency_rad_s),
                      100.0 * c.summary.chatter.out_of_cut_fraction, c.summary.fx.mean);
  }
  md << "\nPlot: `fig13_14.png` (deflection x - u and Fx over time).\n";
  write_file(dir + "/report.md", md.str());
  return cases;
}

Scenario low_immersion_scenario(double radial_fraction, bool down, double feed) {
  Scenario sc = table1_scenario();
  Model& m = sc.model;
  const double r = 0.005;
  m.tool.radius = r;
  m.tool.teeth = 2;
  m.cutting.kt = 6.0e8;
  m.cutting.kr = 2.0e8;
  m.structure.kind = StructureKind::sdof_x;
  m.structure.omega0 = 5793.0;
  m.structure.damping = 0.011;
  m.structure.stiffness = 1.34e6;
  m.structure.damping_reference = DampingReference::relative;
  m.dt = 5.0e-6;
  const double ae = 2.0 * r * radial_fraction;
  m.workpiece.x_begin = 0.0;
  m.workpiece.x_end = 0.5;
  // Down-milling (counter-clockwise tool fed along +x): the material on the +y side, the teeth
  // leave it at the top (90 deg); up-milling: on the -y side, entering at -90 deg.
  m.workpiece.y_begin = down ? r - ae : -0.05;
  m.workpiece.y_end = down ? 0.05 : -(r - ae);
  m.workpiece.initial_dexels = 400;
  sc.feed = feed;
  sc.depth = 0.001;
  sc.rpm = 14000.0;
  // Just in front of the face: the disc meets the band at x = -sqrt(r^2 - (r - ae)^2).
  sc.start = {-std::sqrt(r * r - (r - ae) * (r - ae)) - 1e-4, 0.0};
  sc.duration = 1.0;
  sc.source = fmt::format("<low immersion: {:g} % {}-milling, feed {:g} m/s>", 100.0 * radial_fraction,
                          down ? "down" : "up", feed);
  sc.validate();
  return sc;
}

namespace {

// Low immersion (issue 14): time domain, sdm and zoa for 5 % up- and down-milling, and the feed's
// own effect at the flip-lobe peak of 5 % down-milling. Returns the report's section.
std::string validate_low_immersion(const std::string& dir, const LobeValidationOptions& opt, nlohmann::json& j) {
  std::ostringstream md;
  const double feed = 0.001;  // m/s: 2 um per tooth at 14000 rpm, 0.4 % of the 0.5 mm radial depth
  const auto t0 = std::chrono::steady_clock::now();
  double worst = 0.0;
  std::string worst_at;
  md << "\n## Low radial immersion (5 %, Insperger-Stepan structure)\n\n"
        "922 Hz, damping 0.011 (relative), 1.34e6 N/m, K_t = 6e8, K_n = 2e8 N/m^2, two teeth on a 10 mm tool, "
        "radial depth 0.5 mm, fed at 0.001 m/s (2 um per tooth at 14000 rpm: 0.4 % of the radial depth, where "
        "the linear theory holds), dt = 5 us. Plots: `low_immersion_up.png`, `low_immersion_down.png`.\n\n"
        "| milling | rpm | zoa (mm) | sdm (mm) | time domain (mm) | time domain vs sdm | time-domain frequency (Hz) | sdm frequency (Hz) |\n"
        "|---|---|---|---|---|---|---|---|\n";
  for (bool down : {false, true}) {
    if (opt.progress) opt.progress(0.8 + (down ? 0.07 : 0.0));
    const Scenario sc = low_immersion_scenario(0.05, down, feed);
    const std::string name = down ? "down" : "up";
    LobeOptions curve;
    curve.jobs = opt.jobs;
    curve.rpms = parse_rpm_range("12000:26000:250");
    write_lobes_csv(dir + "/low_" + name + "_zoa.csv", lobes_zoa(sc, curve.rpms), "zoa");
    write_lobes_csv(dir + "/low_" + name + "_sdm.csv", lobes_sdm(sc, curve), "sdm");
    LobeOptions pts = curve;
    pts.rpms = parse_rpm_range("12000:26000:2000");
    const auto td = lobes_time_domain(sc, pts);
    const auto sdm = lobes_sdm(sc, pts);
    const auto zoa = lobes_zoa(sc, pts.rpms);
    write_lobes_csv(dir + "/low_" + name + "_time_domain.csv", td, "time-domain");
    for (std::size_t i = 0; i < pts.rpms.size(); ++i) {
      const double dev = td[i].critical_depth_m / sdm[i].critical_depth_m - 1.0;
      if (std::abs(dev) > std::abs(worst)) {
        worst = dev;
        worst_at = fmt::format("{}-milling at {:g} rpm", name, pts.rpms[i]);
      }
      md << fmt::format("| {} | {:g} | {:.3f} | {:.3f} | {:.3f} | {:+.1f} % | {:.0f} | {:.0f} |\n", name, pts.rpms[i],
                        zoa[i].critical_depth_m * 1e3, sdm[i].critical_depth_m * 1e3, td[i].critical_depth_m * 1e3,
                        100.0 * dev, td[i].chatter_frequency_rad_s / (2.0 * kPi), sdm[i].chatter_frequency_rad_s / (2.0 * kPi));
      j["low_immersion"].push_back({{"milling", name},
                                    {"rpm", pts.rpms[i]},
                                    {"zoa_m", zoa[i].critical_depth_m},
                                    {"sdm_m", sdm[i].critical_depth_m},
                                    {"time_domain_m", td[i].critical_depth_m},
                                    {"deviation_percent", 100.0 * dev}});
    }
  }
  const double sweep_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  j["low_immersion_largest_deviation_percent"] = 100.0 * worst;
  j["low_immersion_sweep_s"] = sweep_s;
  md << fmt::format("\nLargest deviation of the time domain from sdm: **{:+.1f} %** ({}); the sweep (16 time-domain "
                    "speeds, bisected to 0.4 %, undecided runs lengthened) took {:.0f} s on {} threads. zoa, which "
                    "averages the directional matrix over the tooth period, misses the flip lobes entirely.\n",
                    100.0 * worst, worst_at, sweep_s, opt.jobs);

  // The feed's own effect, at the flip-lobe peak of 5 % down-milling (14000 rpm).
  md << "\n### The feed's own effect (5 % down-milling, 14000 rpm, flip lobe)\n\n"
        "sdm takes the engagement of the straight path (entry 64.16 deg, exit 90 deg); `cut engagement` is the "
        "first and last tooth angle with a chip in a rigid run of the dexel model at that feed (the teeth's "
        "trochoidal paths), and sdm is run again with it. `growth zero` is where the time domain's fitted growth "
        "rate crosses zero (a line through four runs at 0.99 to 1.01 of its limit, whatever their verdicts): the "
        "limit without the criterion's thresholds.\n\n"
        "| feed (m/s) | feed per tooth / radial depth | time domain (mm) | growth zero (mm) | sdm (mm) | cut engagement (deg) | sdm with it (mm) |\n"
        "|---|---|---|---|---|---|---|\n";
  if (opt.progress) opt.progress(0.94);
  double small_feed_dev = 0.0, last_td = 0.0, last_sdm = 0.0, last_cut = 0.0, last_exit = 0.0, last_fz = 0.0;
  // The limits at the smallest feed (the reference of the feed's effect) and the offset of the
  // bisected limit from the growth's zero at each feed.
  double first_td = 0.0, first_zero = 0.0, last_zero = 0.0, offset_lo = 1e9, offset_hi = -1e9;
  for (double f : {0.001, 0.0125, 0.025, 0.05}) {
    const Scenario sc = low_immersion_scenario(0.05, true, f);
    LobeOptions one;
    one.rpms = {14000.0};
    const double td = lobes_time_domain(sc, one)[0].critical_depth_m;
    const double sdm = lobes_sdm(sc, one)[0].critical_depth_m;
    const Engagement e = cut_engagement(sc, 14000.0, 0.5 * sdm);
    one.engagement = e;
    const double sdm_cut = lobes_sdm(sc, one)[0].critical_depth_m;
    const double zero = growth_zero_depth(sc, 14000.0, {0.99 * td, 0.997 * td, 1.003 * td, 1.01 * td});
    if (first_td == 0.0) {
      first_td = td;
      first_zero = zero;
    }
    last_zero = zero;
    offset_lo = std::min(offset_lo, td / zero - 1.0);
    offset_hi = std::max(offset_hi, td / zero - 1.0);
    const double fz = f * 60.0 / (14000.0 * 2.0);
    if (fz <= 0.11 * 5e-4) small_feed_dev = std::max(small_feed_dev, std::abs(td / sdm - 1.0));
    last_td = td;
    last_sdm = sdm;
    last_cut = sdm_cut;
    last_exit = e.exit;
    last_fz = fz;
    md << fmt::format("| {:g} | {:.1f} % | {:.2f} | {:.2f} | {:.2f} | {:.2f} .. {:.2f} | {:.2f} |\n", f, 100.0 * fz / 5e-4,
                      td * 1e3, zero * 1e3, sdm * 1e3, e.entry * 180.0 / kPi, e.exit * 180.0 / kPi, sdm_cut * 1e3);
    j["feed_effect"].push_back({{"feed_m_s", f}, {"time_domain_m", td}, {"growth_zero_m", zero}, {"sdm_m", sdm},
                                {"sdm_cut_engagement_m", sdm_cut},
                                {"cut_entry_deg", e.entry * 180.0 / kPi}, {"cut_exit_deg", e.exit * 180.0 / kPi}});
  }
  md << fmt::format(
      "\nUp to a feed per tooth of 11 % of the radial depth the time domain stays within {:.1f} % of sdm. The entry "
      "angle is the workpiece's free edge and does not move; the exit moves past 90 deg (to {:.2f} deg at {:.0f} %; "
      "asin(f_z / 2 r) = {:.2f} deg: the tooth leaves the surface the previous tooth left, shifted by f_z), which "
      "moves sdm's limit by {:+.1f} %. The time domain's limit moves by {:+.1f} % there, with clear verdicts on "
      "either side. Not the criterion: from the smallest feed to the largest, the bisected limit moves by "
      "{:+.1f} % and the fitted growth's zero by {:+.1f} %; the criterion's thresholds (a growth is one that changes "
      "the vibration by more than 25 % over the fit) put the bisected limit {:.1f} to {:.1f} % above that zero at "
      "every feed, and do not move with it. What remains, {:+.1f} % against sdm with the cut engagement, lies "
      "outside sdm's linear model: the regenerated surface is the previous tooth's trochoid, not a circle about "
      "the present centre, so the chip's direction and its modulation differ by O(f_z / r).\n",
      100.0 * small_feed_dev, last_exit * 180.0 / kPi, 100.0 * last_fz / 5e-4,
      90.0 + std::asin(last_fz / (2.0 * 0.005)) * 180.0 / kPi, 100.0 * (last_cut / last_sdm - 1.0),
      100.0 * (last_td / last_sdm - 1.0), 100.0 * (last_td / first_td - 1.0), 100.0 * (last_zero / first_zero - 1.0),
      100.0 * offset_lo, 100.0 * offset_hi, 100.0 * (last_td / last_cut - 1.0));
  j["feed_effect_time_domain_move_percent"] = 100.0 * (last_td / first_td - 1.0);
  j["feed_effect_growth_zero_move_percent"] = 100.0 * (last_zero / first_zero - 1.0);
  return md.str();
}

}  // namespace

void validate_lobes(const std::string& dir, const LobeValidationOptions& opt) {
  make_directories(dir);
  const Scenario best = table2_scenario();
  const Scenario paper = table2_paper_scenario();
  LobeOptions lo;
  lo.jobs = opt.jobs;
  lo.rpms = parse_rpm_range("200:1000:10");
  // Progress: the curves are quick; the time-domain parts dominate.
  std::atomic<int> stage{0};
  const int stages = 5;  // the last: the low-immersion cases
  auto stage_progress = [&](double f) {
    if (opt.progress) opt.progress((stage.load() + f) / stages);
  };
  lo.progress = stage_progress;

  const auto zoa = lobes_zoa(best, lo.rpms);
  const auto sdm = lobes_sdm(best, lo);
  ++stage;
  const auto td = lobes_time_domain(best, lo);
  write_lobes_csv(dir + "/lobes_zoa.csv", zoa, "zoa");
  write_lobes_csv(dir + "/lobes_sdm.csv", sdm, "sdm");
  write_lobes_csv(dir + "/lobes_time_domain.csv", td, "time-domain");
  ++stage;

  // The acceptance speeds, both schemes.
  LobeOptions check = lo;
  check.rpms = {200, 300, 400, 500, 600};
  check.progress = nullptr;
  const auto td_best = lobes_time_domain(best, check);
  const auto td_paper = lobes_time_domain(paper, check);
  const auto zoa_check = lobes_zoa(best, check.rpms);

  // Fig. 15: a grid of simulated points with the best scheme.
  struct Point {
    double rpm, depth;
    bool stable;
  };
  std::vector<Point> points;
  for (double rpm = 200; rpm <= 1000 + 1e-9; rpm += opt.grid_rpm_step) {
    for (double a = 0.005; a <= 0.045 + 1e-9; a += opt.grid_depth_step) points.push_back({rpm, a, true});
  }
  parallel_for(points.size(), opt.jobs, [&](std::size_t i) {
    const RunResult r = run(time_domain_scenario(best, points[i].rpm, points[i].depth));
    points[i].stable = r.summary.chatter.stable;
  }, stage_progress);
  ++stage;
  {
    std::string f = "rpm,depth_m,stable\n";
    for (const auto& p : points) f += fmt::format("{:g},{:.6g},{}\n", p.rpm, p.depth, p.stable ? 1 : 0);
    write_file(dir + "/points.csv", f);
  }

  // Fig. 16: just below and above the critical depth at 600 rpm (5 % either side).
  const double a_crit = td_best[4].critical_depth_m;
  nlohmann::json fig16;
  for (const auto& [name, factor] : {std::pair{"below", 0.95}, std::pair{"above", 1.05}}) {
    Scenario sc = best;
    sc.depth = factor * a_crit;
    sc.duration = 3.0;
    const RunResult r = run(sc);
    make_directories(dir + "/fig16_" + name);
    write_timeseries_csv(dir + "/fig16_" + name + "/timeseries.csv", r.samples);
    nlohmann::json c = chatter_json(r.summary);
    c["depth_m"] = sc.depth;
    fig16[name] = c;
  }
  ++stage;
  stage_progress(0.0);

  nlohmann::json j;
  j["zoa_600rpm_m"] = zoa_check[4].critical_depth_m;
  j["paper_600rpm_m"] = 0.0166;
  j["zoa_minimum_m"] = zoa_minimum_depth(best);
  for (std::size_t i = 0; i < check.rpms.size(); ++i) {
    j["acceptance"].push_back({{"rpm", check.rpms[i]},
                               {"zoa_m", zoa_check[i].critical_depth_m},
                               {"time_domain_best_m", td_best[i].critical_depth_m},
                               {"time_domain_paper_m", td_paper[i].critical_depth_m},
                               {"best_deviation_percent", 100.0 * (td_best[i].critical_depth_m / zoa_check[i].critical_depth_m - 1.0)},
                               {"paper_deviation_percent", 100.0 * (td_paper[i].critical_depth_m / zoa_check[i].critical_depth_m - 1.0)}});
  }
  j["fig16"] = fig16;
  // Compare each grid point with the zoa curve at its speed.
  std::vector<double> grid_rpms;
  for (const auto& p : points) grid_rpms.push_back(p.rpm);
  const auto zoa_grid = lobes_zoa(best, grid_rpms);
  std::size_t agree = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    agree += (points[i].depth < zoa_grid[i].critical_depth_m) == points[i].stable ? 1 : 0;
  }
  j["grid_points"] = points.size();
  j["grid_agreeing_with_zoa"] = agree;
  write_file(dir + "/lobes.json", j.dump(1) + "\n");

  std::ostringstream md;
  md << "# Stability lobes (paper section 3.2.3, Fig. 15 and 16)\n\n"
        "Table 2, full slot, 200..1000 rpm. `zoa` = Altintas-Budak zeroth order; `sdm` = "
        "semi-discretization; `time-domain` = the dexel model with the chatter criterion, depth "
        "bisected to 0.4 %. `best` = arc chips with the exact integrator (first-order hold); "
        "`paper` = the paper's chips with its double-shot Eq. (19).\n\n";
  md << fmt::format("- zoa critical depth at 600 rpm: **{:.2f} mm** (paper: 16.6 mm); zoa absolute "
                    "minimum {:.2f} mm (closed form 8 k0 D (1 + D) / (N k_r) = {:.2f} mm).\n",
                    zoa_check[4].critical_depth_m * 1e3, zoa_minimum_depth(best) * 1e3,
                    8.0 * 1e7 * 0.1 * 1.1 / (10 * 0.6e8) * 1e3);
  md << fmt::format("- Fig. 15 grid: {} of {} simulated points fall on the side of the zoa curve "
                    "the simulation says (stable below, chatter above).\n\n",
                    agree, points.size());
  md << "| rpm | zoa (mm) | time domain, best (mm) | deviation | time domain, paper (mm) | deviation |\n"
        "|---|---|---|---|---|---|\n";
  for (std::size_t i = 0; i < check.rpms.size(); ++i) {
    md << fmt::format("| {:g} | {:.2f} | {:.2f} | {:+.1f} % | {:.2f} | {:+.1f} % |\n", check.rpms[i],
                      zoa_check[i].critical_depth_m * 1e3, td_best[i].critical_depth_m * 1e3,
                      100.0 * (td_best[i].critical_depth_m / zoa_check[i].critical_depth_m - 1.0),
                      td_paper[i].critical_depth_m * 1e3,
                      100.0 * (td_paper[i].critical_depth_m / zoa_check[i].critical_depth_m - 1.0));
  }
  md << fmt::format("\nFig. 16 at 600 rpm: depth {:.2f} mm (5 % below the time-domain limit) is {}; "
                    "{:.2f} mm (5 % above) is {} at {:.0f} rad/s.\n",
                    fig16["below"]["depth_m"].get<double>() * 1e3,
                    fig16["below"]["stable"].get<bool>() ? "stable" : "unstable",
                    fig16["above"]["depth_m"].get<double>() * 1e3,
                    fig16["above"]["stable"].get<bool>() ? "stable" : "unstable",
                    fig16["above"]["chatter_frequency_rad_s"].get<double>());
  md << "\nWhy the paper-faithful scheme sits lower: its chip belongs to the middle of the step "
        "(docs/paper-notes.md item 6) and Eq. (19) holds the force over the next step, so the regenerative "
        "loop carries extra delay, which acts like negative damping. The best scheme takes the chip "
        "at the end of the step and extrapolates the force across the step.\n\n"
        "Plots: `fig15.png` (lobes with simulated points), `fig16.png` (Fx below and above the limit).\n";
  md << validate_low_immersion(dir, opt, j);
  write_file(dir + "/lobes.json", j.dump(1) + "\n");
  write_file(dir + "/report.md", md.str());
}

}  // namespace dexelmill::analysis
