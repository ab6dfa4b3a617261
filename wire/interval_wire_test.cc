// Wire conversions of interval calibrations (wire/interval.h): round trips field by
// field with infinite bounds, every scale kind, the default, and the checks an imported
// calibration must pass.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <utility>

#include "wire/interval.h"
#include "wire/wire_test_support.h"

namespace luxpose::wire {
namespace {

using testdata::ExpectSameInterval;
using testdata::Interval;
using testdata::kInf;

TEST(WireInterval, CalibrationRoundTripsWithInfiniteBounds) {
  v1::IntervalCalibration p;
  ToProto(Interval(), &p);
  EXPECT_EQ(p.scale().kind(), "z");
  EXPECT_EQ(p.count(), 41);
  EXPECT_EQ(p.abs_residuals_mm_size(), 5);
  ASSERT_EQ(p.coverage_by_range_size(), 3);
  EXPECT_TRUE(std::isinf(p.coverage_by_range(2).hi()));
  ASSERT_EQ(p.scale_candidates_size(), 4);
  EXPECT_EQ(p.scale_candidates(2).kind(), "z2");
  EXPECT_EQ(p.stops(), 41);
  EXPECT_TRUE(CheckInterval(p, "interval").ok());
  ExpectSameInterval(FromProto(p), Interval());
}

TEST(WireInterval, EveryScaleKindRoundTripsAndAnUnknownOneIsConstant) {
  const std::pair<ScaleKind, const char*> kinds[] = {{ScaleKind::kConstant, "constant"},
                                                     {ScaleKind::kDepth, "z"},
                                                     {ScaleKind::kDepthSquared, "z2"},
                                                     {ScaleKind::kLux, "lux"}};
  for (const auto& [kind, name] : kinds) {
    IntervalCalibration ic = Interval();
    ic.scale = {kind, 0.75, kind == ScaleKind::kConstant ? 0 : 0.002, 0.2};
    v1::IntervalCalibration p;
    ToProto(ic, &p);
    EXPECT_EQ(p.scale().kind(), name);
    ExpectSameInterval(FromProto(p), ic);
  }
  v1::IntervalCalibration p;
  ToProto(Interval(), &p);
  p.mutable_scale()->set_kind("quadratic");
  p.mutable_scale_candidates(1)->set_kind("cubic");
  const IntervalCalibration back = FromProto(p);
  EXPECT_EQ(back.scale.kind, ScaleKind::kConstant);
  EXPECT_EQ(back.scale.intercept, 1);
  EXPECT_EQ(back.scale_candidates[1].kind, ScaleKind::kConstant);
  EXPECT_NE(CheckInterval(p, "interval").message().find("interval.scale.kind"),
            std::string::npos);
}

// An absent calibration (a version from before) reads as the default one, and passes.
TEST(WireInterval, AnEmptyCalibrationIsTheDefault) {
  const v1::IntervalCalibration empty;
  EXPECT_TRUE(CheckInterval(empty, "interval").ok());
  ExpectSameInterval(FromProto(empty), IntervalCalibration());
}

// Refused, naming the field: the message says which part is wrong.
TEST(WireInterval, CheckRefusesWhatCouldNotServe) {
  const std::pair<void (*)(v1::IntervalCalibration*), const char*> bad[] = {
      {[](v1::IntervalCalibration* p) { p->set_abs_residuals_mm(0, 9); },
       "lateral_x.interval.abs_residuals_mm must be sorted"},
      {[](v1::IntervalCalibration* p) { p->set_count(3); },
       "at most lateral_x.interval.count (3)"},
      {[](v1::IntervalCalibration* p) { p->clear_abs_residuals_mm(); }, "not empty"},
      {[](v1::IntervalCalibration* p) {
         p->mutable_coverage_by_depth(1)->set_coverage(1.5);
       },
       "lateral_x.interval.coverage_by_depth must hold"},
      {[](v1::IntervalCalibration* p) { p->mutable_coverage_by_range(0)->set_lo(kInf); },
       "lateral_x.interval.coverage_by_range must hold"},
      {[](v1::IntervalCalibration* p) { p->add_scale_candidates(); },
       "scale_candidates must hold at most 4"},
      {[](v1::IntervalCalibration* p) { p->mutable_scale()->set_floor(0); },
       "lateral_x.interval.scale must have"},
      {[](v1::IntervalCalibration* p) { p->set_score_rms_mm(std::nan("")); },
       "score_rms_mm must be finite"}};
  for (const auto& [spoil, says] : bad) {
    v1::IntervalCalibration p;
    ToProto(Interval(), &p);
    spoil(&p);
    const Status s = CheckInterval(p, "lateral_x.interval");
    EXPECT_EQ(s.code(), Code::kInvalidArgument) << says;
    EXPECT_NE(s.message().find(says), std::string::npos) << s.message();
  }
}

}  // namespace
}  // namespace luxpose::wire
