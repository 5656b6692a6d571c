// The online chatter detector: runs every cycle in a real-time loop (no allocation, O(1) per call
// except one O(8) fit per 8 tooth periods). Used by the HAL component, the FMU, `dexelmill run`
// and the replay of a HIL record, so that all four flag the same cycle.
//
// Chatter is flagged when the non-synchronous vibration *grows*, not when it is large (see
// docs/paper-notes.md item 15):
// - Once per tooth period (the deflection interpolated to the exact tooth angle between two calls)
//   the third difference of the samples is taken: what repeats every tooth (the forced vibration)
//   cancels, a deflection that changes smoothly with the engagement (entry, corners, a depth ramp)
//   is suppressed by (tau / T)^3, and a vibration at a non-synchronous frequency passes with the
//   gain |1 - exp(i omega tau)|^3.
// - Its RMS over blocks of 8 samples, as log(RMS + 1e-9 x the deflection's RMS) (the floor keeps
//   round-off from looking like growth), is fitted by a line over the last 8 blocks (at least 6):
//   the slope is the growth rate (1/s), with its standard error.
// - Growing: slope above 2.5 standard errors, a rise of more than 2x over the fitted blocks, and
//   the newest block within 2x of the highest (a step or a passing transient is not growth).
// - While the engagement changes (the second difference of the block means of the samples above
//   1e-3 of the deflection: an entry, a corner, a hole's edge; a linear depth ramp has none) or
//   the commanded feed per tooth does (by more than 1e-3 from block to block: a feed or speed
//   change, the adaptive feed acting), and for the 8 blocks of the fit after it, growth is not
//   told from the change: no block counts as growing, and the flag clears only on a clear decay.
//   Chatter is flagged after 3 growing blocks in a row spanning 0.1 s or more (about 0.24 s at
//   100 Hz tooth frequency), or at once when the vibration exceeds 30 % of the feed per tooth
//   (saturated chatter, the tool leaving the cut, as the offline criterion's steady rule).
// - It clears after 8 blocks in a row neither growing nor saturated (a vibration that stopped
//   growing below saturation, or decays once the speed was changed); out of the cut for more than
//   two periods the monitor starts afresh.
// It is the per-cycle counterpart of analysis::detect_chatter, which decides over a whole window.
#pragma once

#include <array>

#include "dexelmill/geometry.hpp"
#include "dexelmill/io.hpp"
#include "dexelmill/tool.hpp"

namespace dexelmill {

class ChatterMonitor {
 public:
  static constexpr int kPhases = 8;      // samples per tooth period, at equally spaced angles
  static constexpr int kBlock = 8;       // tooth periods per block
  static constexpr int kMinBlock = 2;    // ... at least, where the period is long
  static constexpr double kBlockTime = 0.075;  // s: a block of kMinBlock or more closes after this
  static constexpr int kBlocks = 8;      // blocks in the fit (0.64 s at 100 Hz tooth frequency)
  static constexpr int kMinBlocks = 6;   // blocks before a first decision
  static constexpr int kPersist = 3;     // growing blocks in a row before the flag rises
  // s: ... spanning at least this. Where the teeth pass fast, 3 blocks are a few milliseconds (8
  // periods of 0.47 ms: c76 of `validate control`, 25555 rev/min, 5 teeth), less than the
  // structure's own memory (1 / (zeta omega) = 2.7 ms there): blocks of the numerics' noise
  // scatter 3-7x from one to the next, and in 400 of them the fit's test (2.5 standard errors)
  // passes 3 times in a row by chance. Growth that persists for a tenth of the second the flag is
  // due in is no chance; where blocks are 33 ms or longer (tooth frequencies below 240 Hz,
  // Table 2's 100 Hz) 3 blocks span it already.
  static constexpr double kPersistTime = 0.1;
  static constexpr int kQuiet = 8;       // blocks neither growing nor saturated before it clears
  static constexpr double kConfidence = 2.5;   // standard errors
  static constexpr double kSaturated = 0.3;    // of the feed per tooth
  // The level below which growth is not told (of the feed per tooth): the numerics' noise (the
  // dexels' resolution, a tooth's contact timed within a step) reaches a few 1e-4 of it, a
  // machine's sensors more; a vibration of a thousandth of the chip marks no surface.
  static constexpr double kNoiseFloor = 0.0;
  static constexpr double kEngagementChange = 1e-3;  // block means' curvature over the deflection

  // pitch: the period angle of the cut (rad): a tooth pitch, a revolution for variable pitch.
  // teeth: for the feed per tooth in observe().
  void reset(double pitch, int teeth = 1) noexcept;
  // The tool's: its period angle, except for evenly spaced teeth (3 or more) on an eccentric
  // axis (runout_offset, no tooth's own radial runout). The eccentricity changes each tooth's chip
  // by the first harmonic of the tooth's index, e (cos theta_j - cos theta_(j-1)) along the feed,
  // so the forced vibration sampled once per tooth period is a constant plus one sinusoid at the
  // spindle frequency. The samples are taken per tooth period and the sinusoid is cancelled
  // exactly by the notch (1 - 2 cos(2 pi / N) z^-1 + z^-2) on top of the third difference
  // (normalised to gain 1 at half the tooth frequency): once-per-revolution samples (the
  // fallback) would take N times longer, and cancel period-doubling chatter (at half the tooth
  // frequency, which repeats every revolution for an even N) with the runout.
  void reset(const Tool& tool) noexcept;
  // The usual call, once per cycle after Simulator::update: the deflection (x - u), the cumulative
  // angle (from the wrapped one), the commanded feed per tooth (from the commanded positions, not
  // the vibrating tool's) and whether the tool cut this cycle. rpm: the speed's magnitude.
  void observe(const Output& out, double rpm) noexcept;
  // t (s), cumulative spindle angle (rad), deflection (m), feed per tooth (m), whether the tool
  // cuts this cycle. Out of the cut for more than two periods (or with the feed or the spindle
  // stopped) the monitor rests (no chatter) and starts afresh when cutting resumes.
  void update(double t, double spindle_angle, Vec2 deflection, double feed_per_tooth,
              bool in_cut) noexcept;
  bool chatter() const noexcept { return chatter_; }
  double frequency_rad_s() const noexcept { return chatter_ ? frequency_ : 0.0; }
  double level_m() const noexcept { return level_; }  // RMS of the third differences, last block
  double growth_per_s() const noexcept { return growth_; }  // fitted rate, 0 before a fit
  double growth_se_per_s() const noexcept { return growth_se_; }
  // Time (s) the flag last rose, -1 before.
  double flagged_at() const noexcept { return flagged_at_; }

 private:
  void sample(double t, Vec2 d, double feed_per_tooth) noexcept;
  void block(double t, double level, double floor, double feed_per_tooth) noexcept;
  void rest() noexcept;
  void push_call(double t, double angle, Vec2 d) noexcept;

  double pitch_ = 0.0;
  int teeth_ = 1;
  // observe(): the previous cycle's wrapped angle, commanded position and time
  double angle_total_ = 0.0, last_angle_ = 0.0, last_ux_ = 0.0, last_uy_ = 0.0, last_t_ = -1.0;
  double next_angle_ = 0.0;
  bool started_ = false;
  double last_cut_angle_ = 0.0;
  // the last four calls (newest last), for the interpolation to the tooth angle
  std::array<double, 4> call_t_{}, call_a_{};
  std::array<Vec2, 4> call_d_{};
  int calls_ = 0;
  // each phase's last six samples (newest last), the phase of the next sample, and how many
  // whole periods there are (up to 6)
  std::array<std::array<Vec2, 6>, kPhases> hist_{};
  int phase_ = 0, have_ = 0;
  // the eccentric axis' notch (see reset(const Tool&)): its taps on the samples from the newest,
  // and the teeth a block's periods come in multiples of (a revolution: its mean holds the forced
  // vibration's whole sinusoid; 1 without the notch)
  std::array<double, 6> notch_{};
  int unit_ = 1;
  // the current block
  double sum_e2_ = 0.0, sum_p2_ = 0.0;
  Vec2 sum_p_{};
  // the last two block means, and how many blocks the fit window still holds an engagement change
  Vec2 mean1_{}, mean2_{};
  int means_ = 0, settling_ = 0;
  double sum_fz_ = 0.0, last_fz_ = 0.0;  // the commanded feed per tooth, this block and the last
  int in_block_ = 0;
  double block_start_t_ = 0.0, last_sample_t_ = 0.0;  // the sample before the block's first, the last
  int saturated_run_ = 0;
  double saturated_from_ = 0.0;  // the block before the run of saturated ones
  // the fit's ring of (time, log level)
  std::array<double, kBlocks> block_t_{}, block_l_{};
  int blocks_ = 0, head_ = 0;
  int growing_run_ = 0, quiet_run_ = 0;
  double growing_from_ = 0.0, last_block_t_ = 0.0;  // the block before the run of growing ones, the last
  double growth_ = 0.0, growth_se_ = 0.0;
  double level_ = 0.0;
  bool chatter_ = false;
  double flagged_at_ = -1.0;
  // zero crossings, for the frequency
  double slow_mean_ = 0.0;
  double last_dev_ = 0.0;
  double last_crossing_t_ = -1.0;
  double half_period_ = 0.0;
  double frequency_ = 0.0;
};

}  // namespace dexelmill
