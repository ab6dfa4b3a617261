// Wire forms of frames and what the vision module finds in them (luxpose.v1 Frame,
// MarkerDetection, DetectResponse). Pure functions; safe from any thread.
#pragma once

#include "luxpose/v1/camera.pb.h"
#include "luxpose/v1/detection.pb.h"
#include "vision/detector.h"
#include "vision/frame.h"

namespace luxpose::wire {

namespace v1 = ::luxpose::v1;

// A view of the frame's bytes, valid while `p` is.
vision::FrameView FromProto(const v1::Frame& p);
void ToProto(const vision::MarkerPose& m, v1::MarkerDetection* p);
void ToProto(const vision::Detection& d, v1::DetectResponse* p);

}  // namespace luxpose::wire
