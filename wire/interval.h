// Wire forms of interval calibrations (luxpose.v1 IntervalCalibration, IntervalScale,
// ScaleCandidate, CoverageGroup), both ways, and the checks an imported one must pass.
// Pure functions; safe from any thread.
#pragma once

#include "common/status.h"
#include "luxpose/v1/model_version.pb.h"
#include "model/model_version.h"

namespace luxpose::wire {

namespace v1 = ::luxpose::v1;

void ToProto(const IntervalCalibration& cal, v1::IntervalCalibration* p);
// As stored, unchecked: an unknown scale kind reads as constant.
IntervalCalibration FromProto(const v1::IntervalCalibration& p);
// INVALID_ARGUMENT naming `field` when `p` could not serve: residuals out of order or
// too many, an unknown scale kind, a scale that is not finite and positive, or bad
// coverage groups.
Status CheckInterval(const v1::IntervalCalibration& p, const char* field);

}  // namespace luxpose::wire
