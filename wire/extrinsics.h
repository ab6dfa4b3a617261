// Wire forms of camera extrinsics (luxpose.v1 Extrinsics, PointPairs, ExtrinsicsChange),
// and an answer in the robot's frame (the robot_* fields of a Prediction). Pure
// functions; safe from any thread.
#pragma once

#include <vector>

#include "luxpose/v1/extrinsics.pb.h"
#include "luxpose/v1/prediction.pb.h"
#include "model/extrinsics.h"
#include "model/records.h"

namespace luxpose::wire {

namespace v1 = ::luxpose::v1;

void ToProto(const Extrinsics& e, v1::Extrinsics* p);
void ToProto(const ExtrinsicsChange& c, v1::ExtrinsicsChange* p);
// A transform as given: INVALID_ARGUMENT unless the rotation has 9 numbers; scale 0
// means 1. (ValidateTransform checks the rest.)
Result<RigidTransform> FromProto(const v1::Extrinsics& p);
std::vector<PointPair> FromProto(const v1::PointPairs& p);

// Sets the robot-frame fields of `p` from its camera-frame position, standard
// deviations and z interval through `e`.
void AddRobotFrame(const Extrinsics& e, v1::Prediction* p);

}  // namespace luxpose::wire
