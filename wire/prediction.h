// Wire forms of corrections (luxpose.v1 Prediction, MarkerPrediction): what a model
// version answered for a measurement. Pure functions; safe from any thread.
#pragma once

#include <cstdint>

#include "common/status.h"
#include "luxpose/v1/prediction.pb.h"
#include "model/correction.h"
#include "model/one_euro.h"
#include "vision/detector.h"

namespace luxpose::wire {

namespace v1 = ::luxpose::v1;

// The correction of `measured` by model version `version`.
void ToProto(const Correction& c, int64_t version, const Measurement& measured,
             v1::Prediction* p);
// A stream's filter as the client asked for it.
OneEuroSettings FromProto(const v1::OneEuroFilter& p);
// A refused or failed message of a stream or batch, answered in its place: its code,
// message and reason, and no position.
void FailedToProto(const Status& s, v1::Prediction* p);
// A frame of a PredictFrameStream that failed, answered in its place.
void FailedToProto(const Status& s, v1::FramePredictResponse* p);
// A marker found in a frame and its correction: the measurement is the marker's pose
// with the frame's lux.
void ToProto(const vision::MarkerPose& pose, const Correction& c, int64_t version,
             double lux, v1::MarkerPrediction* p);

}  // namespace luxpose::wire
