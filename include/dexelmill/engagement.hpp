// The radial engagement of a cut: the arc of tooth angles over which a tooth is in the material,
// measured from the feed direction (the convention of the stability solvers,
// dexelmill/analysis/stability.hpp: a full slot is entry -pi/2, exit pi/2), and the feed direction.
//
// EngagementMeter measures it from the cut itself, once per revolution: the angles at which teeth
// had a chip, against the commanded feed direction of that cycle; the chatter control asks for
// the stability lobes of the engagement actually cut with it (a pocket's finishing pass at 5 %
// immersion has other lobes than the straight slot the table at load is for). Plain data, no
// allocation; in the simulator's frame (mirrored at y = 0 for a clockwise spindle, where the same
// cut turns counter-clockwise), as the solvers take it.
#pragma once

#include "dexelmill/io.hpp"
#include "dexelmill/tool.hpp"

namespace dexelmill {

struct Engagement {
  double entry = -1.5707963267948966;  // rad, from the feed direction
  double exit = 1.5707963267948966;    // rad
  double feed_angle = 0.0;             // rad, the feed direction from +x in the simulator's frame
};

// Two engagements the same lobes stand for: entry and exit within kEngagementTolerance, the feed
// directions within kFeedAngleTolerance. 0.05 rad is a tenth of the arc of a 6 % immersion
// (acos(0.88) = 0.5 rad) and twice the measurement's resolution at 3 deg per cycle.
inline constexpr double kEngagementTolerance = 0.05;    // rad
inline constexpr double kFeedAngleTolerance = 0.0873;   // rad (5 deg)
bool same_engagement(const Engagement& a, const Engagement& b) noexcept;

// How far past +-pi/2 a straight cut's chip reaches: the tooth's trochoid meets the previous
// tooth's about fz / (2 R) rad behind the centre line, at most 0.1 rad within the feed per tooth
// the material models take (0.2 R), plus the engagement tolerance (0.05 rad). Teeth cutting
// further back (a plunge, a ramp or a helical entry with material all round, a tool buried in a
// corner) cut a chip the stability solvers' law (h = f sin phi on the front half) does not model.
inline constexpr double kBackHalfTolerance = 0.15;  // rad

// A measured engagement: valid once whole revolutions of steady cutting on the front half have
// been seen.
struct MeasuredEngagement {
  bool valid = false;
  bool back_half = false;  // teeth cut beyond +-(pi/2 + kBackHalfTolerance): not valid
  Engagement e;
};

class EngagementMeter {
 public:
  // Revolutions whose extremes make one measurement: a cycle samples each tooth once, so one
  // revolution finds the ends of the arc only to within a cycle's turn; over several the samples
  // fall at other phases (unless the cycle divides the revolution) and the ends sharpen.
  static constexpr int kRevolutions = 4;
  void reset() noexcept { *this = EngagementMeter{}; }
  // One cycle's output (the simulator's: its tooth chips and spindle angle), the simulator's
  // mirror (Simulator::mirror_y) and compiled tool, and the depth of cut (a helical tool's
  // slices lag the tip by up to depth tan(helix) / R: the tip's angle overstates the exit by it).
  void observe(const Output& out, double mirror_y, const Tool& tool, double depth) noexcept;
  // The last whole revolution's engagement; not valid after a revolution in the air, without
  // feed, with the feed turning by more than 30 deg (a corner), with steps of more than a
  // quarter turn (the angles say too little) or with teeth cutting behind the centre line
  // (back_half: no straight cut's lobes stand for it).
  const MeasuredEngagement& last() const noexcept { return last_; }

 private:
  bool placed_ = false;
  double u_x_ = 0.0, u_y_ = 0.0;  // the last cycle's commanded position (simulator's frame)
  double angle_ = 0.0;            // the last spindle angle
  double turned_ = 0.0;           // rad since the revolution began
  // This revolution: the engaged tooth angles' extremes from the feed direction (the tip's; the
  // helix lag is taken off when it is published), whether the cut was steady.
  struct Revolution {
    double lo = 0.0, hi = 0.0;
    bool any = false;
    bool spoiled = false;  // a cycle this revolution said too little
    double lag = 0.0;      // rad, the deepest slice's lag behind the tip
  };
  Revolution now_;
  Revolution past_[kRevolutions];  // the last whole revolutions, past_[0] the newest
  int seen_ = 0;                   // whole revolutions in past_
  double feed_first_ = 0.0, feed_last_ = 0.0;
  bool fed_ = false;
  MeasuredEngagement last_;
};

}  // namespace dexelmill
