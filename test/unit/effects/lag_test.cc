// The lag effect: a shift of the data, not a model term.
#include <gtest/gtest.h>

#include <cmath>

#include "ste/model/effect_registry.h"

namespace ste::model {
namespace {

TEST(LagEffect, IsADataShiftWithOneSearchedParameterAndNoModelTerm) {
  const Effect& e = *effects::Lag();
  EXPECT_TRUE(e.is_data_shift());
  EXPECT_FALSE(e.extends_the_model());
  EXPECT_TRUE(e.blocks().empty());
  EXPECT_EQ(e.added_shared_parameters(), 1);
  ASSERT_EQ(e.reported().size(), 1u);
  EXPECT_EQ(e.reported()[0].prior, ReportedParameter::kNoPrior);
  EffectTerms t;
  t.Add(effects::Lag());
  EXPECT_FALSE(t.any());
}

}  // namespace
}  // namespace ste::model
