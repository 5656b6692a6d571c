#include "dexelmill/analysis/chatter.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <complex>
#include <limits>
#include <fmt/format.h>
#include <unsupported/Eigen/FFT>

namespace dexelmill::analysis {

namespace {
constexpr double kPi = std::numbers::pi;

double rms(const std::vector<double>& v, std::size_t a, std::size_t b) {
  double s = 0.0;
  for (std::size_t i = a; i < b; ++i) s += v[i] * v[i];
  return b > a ? std::sqrt(s / static_cast<double>(b - a)) : 0.0;
}
}  // namespace

LineFit fit_line(const std::vector<double>& x, const std::vector<double>& y) {
  LineFit f;
  const std::size_t n = std::min(x.size(), y.size());
  if (n == 0) return f;
  for (std::size_t q = 0; q < n; ++q) {
    f.mean_x += x[q];
    f.mean_y += y[q];
  }
  f.mean_x /= static_cast<double>(n);
  f.mean_y /= static_cast<double>(n);
  double sxx = 0.0, sxy = 0.0;
  for (std::size_t q = 0; q < n; ++q) {
    sxx += (x[q] - f.mean_x) * (x[q] - f.mean_x);
    sxy += (x[q] - f.mean_x) * (y[q] - f.mean_y);
  }
  if (!(sxx > 0.0)) return f;
  f.slope = sxy / sxx;
  if (n >= 3) {
    double ss = 0.0;
    for (std::size_t q = 0; q < n; ++q) {
      const double e = y[q] - f.mean_y - f.slope * (x[q] - f.mean_x);
      ss += e * e;
    }
    f.slope_se = std::sqrt(ss / static_cast<double>(n - 2) / sxx);
  }
  return f;
}

double dominant_frequency(const std::vector<double>& signal, double dt, double harmonic_rad_s) {
  const std::size_t n = signal.size();
  if (n < 16) return 0.0;
  std::size_t nfft = 1;
  while (nfft < 4 * n) nfft <<= 1;  // zero padding for a finer grid
  // Remove the linear trend (a ramp in depth moves the static deflection), then a Hann window.
  double st = 0.0, sv = 0.0, stt = 0.0, stv = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double ti = static_cast<double>(i);
    st += ti;
    sv += signal[i];
    stt += ti * ti;
    stv += ti * signal[i];
  }
  const double nn = static_cast<double>(n);
  const double slope = (nn * stv - st * sv) / (nn * stt - st * st);
  const double offset = (sv - slope * st) / nn;
  std::vector<double> x(nfft, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    const double w = 0.5 - 0.5 * std::cos(2.0 * kPi * static_cast<double>(i) / static_cast<double>(n - 1));
    x[i] = (signal[i] - offset - slope * static_cast<double>(i)) * w;
  }
  Eigen::FFT<double> fft;
  std::vector<std::complex<double>> spec;
  fft.fwd(spec, x);
  const double dw = 2.0 * kPi / (static_cast<double>(nfft) * dt);  // rad/s per bin
  // Exclude +-2 bins of the original resolution around every tooth-passing harmonic.
  const double guard = 2.0 * 2.0 * kPi / (static_cast<double>(n) * dt);
  std::size_t best = 0;
  double best_mag = 0.0;
  for (std::size_t k = 1; k + 1 < nfft / 2; ++k) {
    const double w = static_cast<double>(k) * dw;
    if (harmonic_rad_s > 0.0) {
      const double r = std::fmod(w, harmonic_rad_s);
      if (std::min(r, harmonic_rad_s - r) < guard) continue;
    }
    const double m = std::abs(spec[k]);
    if (m > best_mag && m >= std::abs(spec[k - 1]) && m >= std::abs(spec[k + 1])) {
      best_mag = m;
      best = k;
    }
  }
  if (best == 0) return 0.0;
  // Parabolic interpolation of the peak on log magnitude.
  const double a = std::log(std::abs(spec[best - 1]) + 1e-300);
  const double b = std::log(std::abs(spec[best]) + 1e-300);
  const double c = std::log(std::abs(spec[best + 1]) + 1e-300);
  const double denom = a - 2.0 * b + c;
  const double shift = denom != 0.0 ? 0.5 * (a - c) / denom : 0.0;
  return (static_cast<double>(best) + std::clamp(shift, -0.5, 0.5)) * dw;
}

double nominal_out_of_cut_fraction(const double* angles, int teeth, double entry, double exit) {
  constexpr int kSamples = 7200;  // 0.05 deg: the fraction to 1.4e-4
  int out = 0;
  for (int k = 0; k < kSamples; ++k) {
    const double theta = 2.0 * kPi * (k + 0.5) / kSamples;
    bool engaged = false;
    for (int j = 0; j < teeth && !engaged; ++j) {
      double phi = std::fmod(theta + angles[j] + kPi, 2.0 * kPi);  // to [-pi, pi)
      if (phi < 0.0) phi += 2.0 * kPi;
      phi -= kPi;
      engaged = phi >= entry && phi <= exit;
    }
    out += engaged ? 0 : 1;
  }
  return static_cast<double>(out) / kSamples;
}

ChatterResult detect_chatter(const std::vector<Sample>& s, std::size_t begin, std::size_t end,
                             double tooth_period, double feed_per_tooth, double nominal_out_of_cut) {
  ChatterResult r;
  end = std::min(end, s.size());
  if (end <= begin + 2) {
    r.reason = "no settled window";
    return r;
  }
  std::size_t in_air = 0;
  for (std::size_t i = begin; i < end; ++i) in_air += s[i].chip_max == 0.0 ? 1 : 0;
  r.out_of_cut_fraction = static_cast<double>(in_air) / static_cast<double>(end - begin);

  // Once-per-tooth-period samples of the deflection, by linear interpolation in time.
  const double t0 = s[begin].t, t1 = s[end - 1].t;
  std::vector<double> px, py;
  std::size_t i = begin;
  for (double t = t0; t <= t1; t += tooth_period) {
    while (i + 1 < end && s[i + 1].t < t) ++i;
    if (i + 1 >= end) break;
    const double w = (t - s[i].t) / (s[i + 1].t - s[i].t);
    const double dx0 = s[i].x - s[i].u_x, dx1 = s[i + 1].x - s[i + 1].u_x;
    const double dy0 = s[i].y - s[i].u_y, dy1 = s[i + 1].y - s[i + 1].u_y;
    px.push_back(dx0 + w * (dx1 - dx0));
    py.push_back(dy0 + w * (dy1 - dy0));
  }
  if (px.size() < 10) {
    r.reason = "window shorter than 9 tooth periods";
    return r;
  }
  // D_k: the difference between the deflection and itself one period earlier, as RMS over period
  // k + 1 of the window. That is the Poincare section's difference taken at every phase of the
  // period at once: a vibration near a multiple of the tooth frequency beats slowly when sampled
  // at one phase, its RMS over all phases does not.
  const std::size_t n = px.size() - 1;
  std::vector<double> sum(n, 0.0);
  std::vector<int> count(n, 0);
  std::size_t j = begin;
  for (std::size_t k = begin; k < end; ++k) {
    const double t = s[k].t;
    const double period_index = std::floor((t - t0) / tooth_period);
    if (period_index < 1.0 || period_index > static_cast<double>(n)) continue;
    const double tb = t - tooth_period;
    while (j + 1 < end && s[j + 1].t < tb) ++j;
    const double w = std::clamp((tb - s[j].t) / (s[j + 1].t - s[j].t), 0.0, 1.0);
    const double bx = (s[j].x - s[j].u_x) + w * ((s[j + 1].x - s[j + 1].u_x) - (s[j].x - s[j].u_x));
    const double by = (s[j].y - s[j].u_y) + w * ((s[j + 1].y - s[j + 1].u_y) - (s[j].y - s[j].u_y));
    const double ex = s[k].x - s[k].u_x - bx, ey = s[k].y - s[k].u_y - by;
    const std::size_t q = static_cast<std::size_t>(period_index) - 1;
    sum[q] += ex * ex + ey * ey;
    ++count[q];
  }
  std::vector<double> d(n, 0.0);
  for (std::size_t q = 0; q < n; ++q) d[q] = count[q] > 0 ? std::sqrt(sum[q] / count[q]) : 0.0;
  const double r2 = rms(d, n / 3, 2 * n / 3);
  const double r3 = rms(d, 2 * n / 3, n);
  r.decided = true;
  r.nonsync_rms_m = r3;
  r.growth_ratio = r2 > 0.0 ? r3 / r2 : (r3 > 0.0 ? 1e9 : 1.0);

  // The scale of the response: the deflection's RMS over the window (its static part and the
  // forced vibration). The noise floor is relative to it, so that no threshold moves with the
  // feed per tooth (in the linear regime the whole response scales with the feed).
  double scale = 0.0;
  for (std::size_t k = begin; k < end; ++k) {
    const double ex = s[k].x - s[k].u_x, ey = s[k].y - s[k].u_y;
    scale += ex * ex + ey * ey;
  }
  scale = std::sqrt(scale / static_cast<double>(end - begin));

  // Growth: log of the RMS of D over blocks of the last two thirds of the window (blocks average
  // the beat of a Hopf vibration with the section), fitted by a line; slope per period of the cut,
  // its standard error from the residuals.
  const std::size_t f0 = n / 3, fit = n - f0;
  const std::size_t blocks = std::clamp<std::size_t>(fit / 6, 3, 16);
  const std::size_t len = fit / blocks;
  std::vector<double> xs, ys;
  for (std::size_t b = 0; b < blocks; ++b) {
    const double v = rms(d, f0 + b * len, f0 + (b + 1) * len);
    if (v <= 0.0) continue;
    xs.push_back(static_cast<double>(f0 + b * len) + 0.5 * static_cast<double>(len));
    ys.push_back(std::log(v));
  }
  // The typical block level before the last third (the median: a beat's troughs do not count as
  // the level a chatter grew from): the residue, or the seed a chatter grew from.
  double least = 0.0;
  {
    const std::size_t early_blocks = std::clamp<std::size_t>((2 * n / 3) / 6, 1, 16);
    const std::size_t early_len = (2 * n / 3) / early_blocks;
    std::vector<double> levels;
    for (std::size_t b = 0; b < early_blocks && early_len > 0; ++b) {
      levels.push_back(rms(d, b * early_len, (b + 1) * early_len));
    }
    if (!levels.empty()) {
      std::nth_element(levels.begin(), levels.begin() + levels.size() / 2, levels.end());
      least = levels[levels.size() / 2];
    }
  }
  double slope = 0.0, se = 0.0;
  if (xs.size() >= 3) {
    const LineFit line = fit_line(xs, ys);
    slope = line.slope;
    se = line.slope_se;
  }
  r.growth_per_period = slope;
  r.growth_per_s = slope / tooth_period;
  r.growth_se_per_s = se / tooth_period;
  const double span = static_cast<double>(fit);  // periods the fit covers
  // Confident: the slope 3 standard errors away from zero. Relevant: a change of more than 25 %
  // over the fitted span (smaller drifts of a steady vibration are not chatter).
  constexpr double kZ = 3.0;
  const double relevant = std::log(1.25) / span;
  // A steady non-synchronous vibration above this fraction of the deflection is a limit cycle; below
  // it, the dexel model's own residue: measured up to 0.23 % of the deflection (the low-immersion
  // benchmark, 5 % up-milling at 18000 rpm, at 0.5 and 2 mm, 11 and 45 % of the critical depth),
  // limit cycles from 7.7 % (the variable-pitch cutter at 400 rev/min).
  constexpr double kLimitCycleLevel = 0.01;
  const double nominal_in = nominal_out_of_cut >= 0.0 ? 1.0 - nominal_out_of_cut : 1.0;
  const double lost = nominal_out_of_cut >= 0.0 ? r.out_of_cut_fraction - nominal_out_of_cut : 0.0;
  const bool growing = slope > kZ * se && slope > relevant;
  // A mode growing from a small seed is a clean exponential: its fit has a tiny standard error.
  constexpr double kZSmall = 10.0;
  if (r3 <= 1e-3 * scale && r3 > 1e-6 * scale && growing && slope > kZSmall * se) {
    // Small but growing: near the limit the growth is slow (0.3 1/s at 0.5 % above it in 5 %
    // down-milling at 24000 rpm, from 8e-4 of the deflection, at 180 standard errors) and a
    // vibration that started from a small seed does not reach the level of a residue within the
    // window. The fit decides, when it is that clean: at this level the dexel model's own noise
    // also shows "growth" at 3 to 4.5 standard errors (Table 2 at 860 rpm, 14.6 to 14.9 mm, 5e-5
    // of the deflection, 20 % below the limit). Below 1e-6 of the deflection nothing is decided:
    // there lies the rounding of the positions (3e-9 to 9e-9 of the deflection measured in 5 %
    // up-milling at 0.01 and 1 mm depth, with a spurious "growth" of 1.5 to 2 1/s).
    r.stable = false;
    r.reason = fmt::format("non-synchronous vibration growing ({:.3g} +- {:.2g} 1/s) from a small seed ({:.2g} "
                           "of the deflection)",
                           r.growth_per_s, r.growth_se_per_s, r3 / scale);
  } else if (r3 <= 1e-3 * scale || r3 == 0.0) {
    r.stable = true;
    r.reason = "non-synchronous vibration below the noise floor (1e-3 of the deflection)";
  } else if (nominal_out_of_cut >= 0.0 && lost > std::min(0.02, 0.2 * nominal_in)) {
    r.stable = false;
    r.reason = fmt::format(
        "the tool jumps out of the cut: out of cut {:.1f} % of the time, {:.1f} % by the geometry of the cut "
        "(the teeth lose {:.0f} % of their engaged time)",
        100.0 * r.out_of_cut_fraction, 100.0 * nominal_out_of_cut, 100.0 * lost / nominal_in);
  } else if (growing) {
    r.stable = false;
    r.reason = fmt::format("non-synchronous vibration growing ({:.3g} +- {:.2g} 1/s)", r.growth_per_s,
                           r.growth_se_per_s);
  } else if (slope < -kZ * se && slope < -relevant) {
    r.stable = true;
    r.reason = fmt::format("non-synchronous vibration decaying ({:.3g} +- {:.2g} 1/s)", r.growth_per_s,
                           r.growth_se_per_s);
  } else if (least > 0.0 && r3 > 5.0 * least) {
    r.stable = false;
    r.reason = fmt::format("non-synchronous vibration grew {:.0f}-fold within the window and saturated", r3 / least);
  } else if (r3 > 0.5 * scale) {
    r.stable = false;
    r.reason = fmt::format("saturated non-synchronous vibration ({:.0f} % of the deflection)", 100.0 * r3 / scale);
  } else if (r3 > 0.3 * feed_per_tooth) {
    r.stable = false;
    r.reason = fmt::format("saturated non-synchronous vibration ({:.0f} % of the feed per tooth)",
                           100.0 * r3 / feed_per_tooth);
  } else if (std::abs(slope) + kZ * se < relevant && slope > -kZ * se && r3 > kLimitCycleLevel * scale) {
    // Neither growing nor decaying (not even slowly: no decay 3 standard errors from zero), and
    // above what the numerics leave: a limit cycle. A stable cut's free vibration decays (at the
    // rate of sdm's spectral radius); one that keeps its level is self-excited and held there by
    // a nonlinearity: chatter, however small (the variable-pitch cutter at 400 rev/min: 7.7-17 %
    // of the deflection, where sdm and the delay equation integrated directly grow).
    r.stable = false;
    r.reason = fmt::format("steady non-synchronous vibration, a limit cycle ({:.2g} % of the deflection, neither "
                           "growing nor decaying: {:.3g} +- {:.2g} 1/s)",
                           100.0 * r3 / scale, r.growth_per_s, r.growth_se_per_s);
  } else if (std::abs(slope) + kZ * se < relevant) {
    r.stable = true;
    r.reason = fmt::format("steady small non-synchronous vibration ({:.2g} % of the deflection, not growing: "
                           "{:.3g} +- {:.2g} 1/s): the numerics' residue",
                           100.0 * r3 / scale, r.growth_per_s, r.growth_se_per_s);
  } else {
    // Neither clearly growing nor clearly steady: the best guess, and a longer run would tell.
    r.undecided = true;
    r.stable = slope <= 0.0;
    r.reason = fmt::format("undecided, run longer: growth {:.3g} +- {:.2g} 1/s over {:.0f} periods", r.growth_per_s,
                           r.growth_se_per_s, span);
  }

  // Spectrum of the deflection's change over one period of the cut, d(t) = e(t) - e(t - T), over
  // the last half of the window, in the direction (x or y) where d is larger: a structure flexible
  // in y only, or a cut fed along y, chatters in y. What repeats every period (the forced response,
  // and at low immersion the free ringing every entry leaves, near a tooth harmonic) cancels in d;
  // the non-synchronous vibration stays (doubled at a flip's odd half-harmonics).
  const std::size_t half = begin + (end - begin) / 2;
  const double dt = (s[end - 1].t - s[half].t) / static_cast<double>(end - 1 - half);
  const double lag = tooth_period / dt;  // samples per period
  const auto lag_i = static_cast<std::size_t>(std::floor(lag));
  const double lag_f = lag - static_cast<double>(lag_i);
  std::vector<double> dx, dy;
  for (std::size_t k = half; k < end; ++k) {
    if (k < begin + lag_i + 1) continue;
    // e(t - T) between the samples lag_i and lag_i + 1 back
    const Sample& a0 = s[k - lag_i];
    const Sample& a1 = s[k - lag_i - 1];
    const double back_x = (1.0 - lag_f) * (a0.x - a0.u_x) + lag_f * (a1.x - a1.u_x);
    const double back_y = (1.0 - lag_f) * (a0.y - a0.u_y) + lag_f * (a1.y - a1.u_y);
    dx.push_back(s[k].x - s[k].u_x - back_x);
    dy.push_back(s[k].y - s[k].u_y - back_y);
  }
  const auto variance = [](const std::vector<double>& v) {
    double m = 0.0, q = 0.0;
    for (double e : v) m += e;
    m /= static_cast<double>(std::max<std::size_t>(v.size(), 1));
    for (double e : v) q += (e - m) * (e - m);
    return q;
  };
  r.chatter_frequency_rad_s =
      dominant_frequency(variance(dy) > variance(dx) ? dy : dx, dt, 2.0 * kPi / tooth_period);
  return r;
}

// Depth at which a ramp pass became unstable. The deflection is sampled once per tooth period;
// second differences remove what the ramp itself changes steadily (the static deflection), and
// leave the non-synchronous vibration. Its envelope (running maximum over 11 samples) decays, may
// sink into the numerical noise floor, and grows once the depth passes the critical one. Near
// the limit the growth rate is proportional to the distance from it, so the log envelope is a
// parabola in depth whose vertex is the critical depth: fitted on the growth branch (from 1000
// times the floor on), so the floor does not bias it. 0 when the pass shows no growth.
double onset_depth(const std::vector<Sample>& s, std::size_t begin, std::size_t end, double tooth_period) {
  std::vector<double> p, depth;
  double next = s[begin].t;
  for (std::size_t i = begin; i < end; ++i) {
    if (s[i].t < next) continue;
    next += tooth_period;
    p.push_back(s[i].x - s[i].u_x);
    depth.push_back(s[i].depth);
  }
  if (p.size() < 40) return 0.0;
  std::vector<double> l(p.size() - 2);
  for (std::size_t k = 1; k + 1 < p.size(); ++k) l[k - 1] = std::log(std::abs(p[k + 1] - 2.0 * p[k] + p[k - 1]) + 1e-30);
  std::vector<double> env(l.size());
  for (std::size_t k = 0; k < l.size(); ++k) {
    double m = -1e300;
    for (std::size_t j = k >= 5 ? k - 5 : 0; j < std::min(l.size(), k + 6); ++j) m = std::max(m, l[j]);
    env[k] = m;
  }
  const std::size_t skip = env.size() / 5;
  const auto lowest = std::min_element(env.begin() + static_cast<std::ptrdiff_t>(skip), env.end());
  const double floor = *lowest;
  // Growth that lasts: the vibration at the end of the pass (its last tenth) within a factor of 10
  // of its largest after the lowest point; a transient (a feed change, a junction) that rose and
  // decayed again is no onset.
  const double top = *std::max_element(lowest, env.end());
  const double end_level = *std::max_element(env.end() - static_cast<std::ptrdiff_t>(std::max<std::size_t>(1, env.size() / 10)), env.end());
  if (end_level < top - std::log(10.0)) return 0.0;
  // Least squares of env = A + B a + C a^2 over the growth branch: on a ramp through the critical
  // depth a_c the growth rate is linear in a - a_c, so the log amplitude is a parabola with its
  // vertex at a_c - while the vibration is linear. Where it saturates (the tool leaves the cut:
  // within a factor of 10 of the largest level) the parabola no longer holds and would pull the
  // vertex towards the saturation's depth, which moves with the seed the entry left.
  double sx[5] = {0, 0, 0, 0, 0}, sy[3] = {0, 0, 0};
  std::size_t n = 0;
  for (auto it = lowest; it != env.end(); ++it) {
    if (*it < floor + std::log(1e3) || *it > top - std::log(10.0)) continue;
    const double a = depth[static_cast<std::size_t>(it - env.begin()) + 1] * 1e3;  // mm, for conditioning
    double ak = 1.0;
    for (int q = 0; q < 5; ++q) {
      sx[q] += ak;
      if (q < 3) sy[q] += ak * *it;
      ak *= a;
    }
    ++n;
  }
  if (n < 10) return 0.0;
  Eigen::Matrix3d m;
  m << sx[0], sx[1], sx[2], sx[1], sx[2], sx[3], sx[2], sx[3], sx[4];
  const Eigen::Vector3d c = m.ldlt().solve(Eigen::Vector3d(sy[0], sy[1], sy[2]));
  if (!(c(2) > 0.0)) return 0.0;
  return -c(1) / (2.0 * c(2)) * 1e-3;
}

}  // namespace dexelmill::analysis
