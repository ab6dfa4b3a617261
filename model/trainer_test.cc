// TrainModel (model/trainer.h): ranges it skips, and the options it refuses.
#include "model/trainer.h"

#include <gtest/gtest.h>

#include "common/status.h"
#include "model/test_data.h"

namespace luxpose {
namespace {

using testdata::ActeckRun;
using testdata::Boundaries;
using testdata::ZOnlyRail;

TEST(TrainModel, SkipsRangesAndFailsOnlyWhenNoneFits) {
  auto samples = ZOnlyRail(20, 50);  // lux 50..120
  auto model = TrainModel(samples, Boundaries({300}));
  ASSERT_TRUE(model.ok()) << model.status().ToString();
  EXPECT_TRUE(model->ranges[0].fit);
  EXPECT_FALSE(model->ranges[1].fit);
  EXPECT_EQ(model->ranges[1].samples, 0u);

  TrainOptions tiny = Boundaries({60, 80, 100});
  auto none = TrainModel(ZOnlyRail(9, 50), tiny);
  ASSERT_FALSE(none.ok());
  EXPECT_EQ(none.status().code(), Code::kFailedPrecondition);
  EXPECT_NE(none.status().message().find("no light range could be fitted"),
            std::string::npos);
}

TEST(TrainModel, RejectsMinimumBelowFloor) {
  TrainOptions o;
  o.min_samples_per_range = 5;
  auto model = TrainModel(ActeckRun(), o);
  ASSERT_FALSE(model.ok());
  EXPECT_EQ(model.status().code(), Code::kInvalidArgument);
}

}  // namespace
}  // namespace luxpose
