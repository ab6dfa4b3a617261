// The closed sets the contract carries as strings and, beside them, as enums
// (wire/enums.h): every value has its own enum and comes back; unknown ones do not.
#include <gtest/gtest.h>

#include <set>

#include "wire/enums.h"

namespace luxpose::wire {
namespace {

TEST(WireEnums, EveryMethodHasItsOwnEnumAndComesBack) {
  std::set<int> seen;
  for (Method m : {Method::kSimple, Method::kFixed, Method::kAuto, Method::kFixedFallback,
                   Method::kFixedShrunk}) {
    const v1::TrainingMethod e = TrainingMethodOf(m);
    EXPECT_NE(e, v1::TRAINING_METHOD_UNSPECIFIED) << MethodName(m);
    EXPECT_TRUE(seen.insert(e).second) << MethodName(m);
    EXPECT_EQ(MethodFrom(e), m) << MethodName(m);
  }
  EXPECT_EQ(v1::TrainingMethod_Name(TrainingMethodOf(Method::kFixedShrunk)),
            "TRAINING_METHOD_FIXED_SHRUNK");
  EXPECT_EQ(MethodFrom(v1::TRAINING_METHOD_UNSPECIFIED), std::nullopt);
  EXPECT_EQ(MethodFrom(static_cast<v1::TrainingMethod>(99)), std::nullopt);
}

TEST(WireEnums, EveryScaleKindHasItsOwnEnumAndComesBack) {
  std::set<int> seen;
  for (ScaleKind k : kScaleKinds) {
    const v1::IntervalScaleKind e = IntervalScaleKindOf(k);
    EXPECT_NE(e, v1::INTERVAL_SCALE_KIND_UNSPECIFIED) << ScaleKindName(k);
    EXPECT_TRUE(seen.insert(e).second) << ScaleKindName(k);
    EXPECT_EQ(ScaleKindFrom(e), k) << ScaleKindName(k);
  }
  EXPECT_EQ(IntervalScaleKindOf(ScaleKind::kDepthSquared), v1::INTERVAL_SCALE_KIND_Z2);
  EXPECT_EQ(ScaleKindFrom(v1::INTERVAL_SCALE_KIND_UNSPECIFIED), std::nullopt);
}

TEST(WireEnums, SourcesAndSchemesByTheirStrings) {
  EXPECT_EQ(ExtrinsicsSourceOf("pairs"), v1::EXTRINSICS_SOURCE_PAIRS);
  EXPECT_EQ(ExtrinsicsSourceOf("matrix"), v1::EXTRINSICS_SOURCE_MATRIX);
  EXPECT_EQ(ExtrinsicsSourceOf(""), v1::EXTRINSICS_SOURCE_UNSPECIFIED);
  EXPECT_EQ(HoldoutSchemeOf("leave-one-stop-out"), v1::HOLDOUT_SCHEME_LEAVE_ONE_STOP_OUT);
  EXPECT_EQ(HoldoutSchemeOf("k-fold by stop"), v1::HOLDOUT_SCHEME_K_FOLD_BY_STOP);
  EXPECT_EQ(HoldoutSchemeOf("bootstrap"), v1::HOLDOUT_SCHEME_UNSPECIFIED);
}

}  // namespace
}  // namespace luxpose::wire
