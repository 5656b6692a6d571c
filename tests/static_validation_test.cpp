// The static validation pipeline (validate static) on a coarse sweep: Eq. 14 and the Fig. 9
// limits as the issue requires them.
#include <gtest/gtest.h>

#include "dexelmill/validation/static_validation.hpp"

using namespace dexelmill;
using namespace dexelmill::analysis;

TEST(StaticValidation, ArcSchemeMeetsOrBeatsThePapersFig9Limits) {
  StaticOptions opt;
  opt.rpm_from = 1000;
  opt.rpm_to = 10000;
  opt.rpm_step = 1000;
  opt.schemes = {Scheme::arc};
  const StaticReport rep = validate_static(opt);
  ASSERT_EQ(rep.limits.size(), 3u);
  for (const SweepLimit& l : rep.limits) {
    EXPECT_GE(l.usable_up_to_rpm, l.paper_limit_rpm) << "dt " << l.dt;
  }
  for (const Eq14Result& e : rep.eq14) {
    EXPECT_NEAR(e.simulated.x, -180.0, 1.8);  // 1 %
    EXPECT_NEAR(e.simulated.y, -300.0, 3.0);
  }
}

TEST(StaticValidation, PaperSchemeHalfStepLagSetsItsMeanError) {
  // docs/paper-notes.md item 6: with the paper's scheme E_mean ~ 100 * Omega * dt / pi percent. At 2000 rpm
  // and 1 ms that is 6.7 %; accept 3 % to 10 % (the chord error adds to and partly cancels it).
  const CaseResult c = run_static_case({"t", "t", 1, 2000, 0.02, 1e-3, ""}, Scheme::paper);
  EXPECT_GT(c.error.e_mean_percent, 3.0);
  EXPECT_LT(c.error.e_mean_percent, 10.0);
}
