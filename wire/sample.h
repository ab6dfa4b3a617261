// Wire forms of measurements and samples (luxpose.v1 Measurement, Sample, SampleError,
// StopDetection), both ways. Pure functions; safe from any thread.
#pragma once

#include "luxpose/v1/prediction.pb.h"
#include "luxpose/v1/run.pb.h"
#include "model/sample.h"

namespace luxpose::wire {

namespace v1 = ::luxpose::v1;

Measurement FromProto(const v1::Measurement& p);
void ToProto(const Measurement& m, v1::Measurement* p);

// A sample's pose, light and truth (its frames, if any, are not domain values).
Sample FromProto(const v1::Sample& p);
void ToProto(const Sample& s, v1::Sample* p);

void ToProto(const SampleProblem& problem, v1::SampleError* p);
void ToProto(const DetectedStop& stop, v1::StopDetection* p);

}  // namespace luxpose::wire
