// JSON forms of the luxpose messages, as luxposectl --json prints them. Field names are
// part of the CLI's contract: lengths end in _mm, light is lux.
#pragma once

#include <nlohmann/json.hpp>

#include "luxpose/v1/camera.pb.h"
#include "luxpose/v1/detection.pb.h"
#include "luxpose/v1/extrinsics.pb.h"
#include "luxpose/v1/model_management.pb.h"
#include "luxpose/v1/model_version.pb.h"
#include "luxpose/v1/monitoring.pb.h"
#include "luxpose/v1/prediction.pb.h"
#include "luxpose/v1/run.pb.h"

namespace luxpose {

nlohmann::json ToJson(const v1::Camera& c);
nlohmann::json ToJson(const v1::Run& r);
nlohmann::json ToJson(const v1::ModelVersion& m);
nlohmann::json ToJson(const v1::Prediction& p);
nlohmann::json ToJson(const v1::VerifyResponse& r);
nlohmann::json ToJson(const v1::DriftResponse& r);
nlohmann::json ToJson(const v1::CompareResponse& r);
nlohmann::json ToJson(const v1::ExtrinsicsResponse& r);
nlohmann::json ToJson(const v1::ExtrinsicsHistory& h);
nlohmann::json ToJson(const v1::UploadRunResponse& r);
nlohmann::json ToJson(const v1::MarkerDetection& m);
nlohmann::json ToJson(const v1::DetectResponse& d);
// The first tracked marker's prediction at the top level (z_mm, measured_z_mm, ...),
// every marker under "markers".
nlohmann::json ToJson(const v1::FramePredictResponse& r);
// Where an alias points after `models activate` or `models rollback`.
nlohmann::json ToJson(const v1::AliasState& a);

}  // namespace luxpose
