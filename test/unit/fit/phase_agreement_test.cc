// ComparePhases: which single-phase fits it compares, and the z it reports,
// against numbers worked by hand.
#include <gtest/gtest.h>

#include <cmath>

#include "ste/fit/phase_sets.h"

namespace ste::fit {
namespace {

using trajectory::FlightPhase;

PhaseSetFit Set(FlightPhase phase, double cd0, double cd0_sd, double e, double e_sd, bool mass_identified = true) {
  PhaseSetFit s;
  s.phases = {phase};
  s.converged = true;
  s.cd0 = cd0, s.cd0_sd = cd0_sd, s.e = e, s.e_sd = e_sd;
  s.mass_identified = mass_identified;
  return s;
}

TEST(PhaseAgreement, ComparesTheTwoBestDeterminedPhases) {
  PhaseSetFit joint = Set(FlightPhase::kClimb, 0.024, 0.0007, 0.81, 0.046);
  joint.phases = {FlightPhase::kClimb, FlightPhase::kDescent};  // the joint fit is never compared
  const PhaseAgreement a = ComparePhases({Set(FlightPhase::kClimb, 0.0237, 0.0010, 0.784, 0.049),
                                          Set(FlightPhase::kClimbHigh, 0.0201, 0.0030, 0.60, NAN),
                                          Set(FlightPhase::kDescent, 0.0250, 0.0011, 0.823, 0.048), joint});
  ASSERT_TRUE(a.available);
  EXPECT_EQ(a.first, "climb");
  EXPECT_EQ(a.second, "descent");
  EXPECT_NEAR(a.cd0_z, (0.0237 - 0.0250) / std::hypot(0.0010, 0.0011), 1e-12);  // -0.88
  EXPECT_NEAR(a.e_z, (0.784 - 0.823) / std::hypot(0.049, 0.048), 1e-12);
  EXPECT_TRUE(a.agree);
  // Three sd apart: a disagreement.
  const PhaseAgreement b = ComparePhases({Set(FlightPhase::kClimb, 0.0200, 0.0010, 0.8, 0.05),
                                          Set(FlightPhase::kDescent, 0.0250, 0.0012, 0.8, 0.05)});
  EXPECT_NEAR(b.cd0_z, -0.005 / std::hypot(0.0010, 0.0012), 1e-12);  // -3.2
  EXPECT_FALSE(b.agree);
}

// A descent alone without a known mass sits wherever its priors put the mass:
// its polar is no evidence for or against the climb's.
TEST(PhaseAgreement, LeavesOutADescentWhoseMassIsNotIdentified) {
  const PhaseAgreement a = ComparePhases({Set(FlightPhase::kClimb, 0.0144, 0.0043, 0.80, 0.05),
                                          Set(FlightPhase::kDescent, 0.0177, 0.0018, 0.80, 0.05, false)});
  EXPECT_FALSE(a.available);
  EXPECT_NE(a.note.find("does not identify its mass"), std::string::npos) << a.note;
  // With a second phase that identifies its mass the comparison is made without the descent.
  const PhaseAgreement b = ComparePhases({Set(FlightPhase::kClimb, 0.0144, 0.0043, 0.80, 0.05),
                                          Set(FlightPhase::kDescent, 0.0177, 0.0018, 0.80, 0.05, false),
                                          Set(FlightPhase::kClimbHigh, 0.0201, 0.0030, 0.70, 0.05)});
  ASSERT_TRUE(b.available);
  EXPECT_EQ(b.first, "climb-high");
  EXPECT_EQ(b.second, "climb");
}

}  // namespace
}  // namespace ste::fit
