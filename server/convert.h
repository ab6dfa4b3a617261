// Translation between the wire contract (luxpose.v1) and the domain types.
#pragma once

#include "luxpose/v1/luxpose.grpc.pb.h"
#include "model/camera.h"
#include "model/model_version.h"
#include "model/sample.h"
#include "server/engine.h"
#include "server/sample_proto.h"
#include "storage/store.h"

namespace luxpose::server {

namespace v1 = ::luxpose::v1;

// The camera's vision config, when the message carries intrinsics and a marker.
std::optional<VisionConfig> VisionFromProto(const v1::Camera& p);
// A view of the frame's bytes, valid while `p` is.
vision::FrameView FromProto(const v1::Frame& p);
void ToProto(const vision::MarkerPose& m, v1::MarkerDetection* p);
void ToProto(const vision::Detection& d, v1::DetectResponse* p);
void ToProto(const FramePrediction& f, double lux, v1::FramePredictResponse* p);
void ToProto(const Measurement& m, v1::Measurement* p);
void ToProto(const CameraView& c, v1::Camera* p);
void ToProto(const storage::Run& r, v1::Run* p);
// `aliases`: the camera's aliases; those pointing at `m` are listed in the message.
void ToProto(const ModelVersion& m, const std::map<std::string, int64_t>& aliases,
             v1::ModelVersion* p);
// A version as a client sent it (ImportModel). INVALID_ARGUMENT for bad boundaries.
Result<ModelVersion> FromProto(const v1::ModelVersion& p);
void ToProto(const PredictOutcome& o, const Measurement& measured, v1::Prediction* p);

}  // namespace luxpose::server
