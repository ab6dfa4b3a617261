// The luxpose answers as luxposectl --json prints them: each message's ProtoJson
// (proto3 JSON mapping, int64 as numbers, NaN and infinities as null) plus, for the
// messages below, the fields the CLI adds, each named in docs/api.md#the-clis-json.
// Pure functions: any thread may call them.
#pragma once

#include <nlohmann/json.hpp>

#include "client/proto_json.h"
#include "luxpose/v1/camera.pb.h"
#include "luxpose/v1/detection.pb.h"
#include "luxpose/v1/extrinsics.pb.h"
#include "luxpose/v1/model_version.pb.h"
#include "luxpose/v1/monitoring.pb.h"
#include "luxpose/v1/prediction.pb.h"
#include "luxpose/v1/run.pb.h"

namespace luxpose {

// A message as --json prints it: ProtoJson, and for the messages below with the fields
// the CLI adds (or keeps in their older form) merged in. A document the CLI made itself
// prints as it is.
inline nlohmann::json ToJson(const google::protobuf::Message& m) { return ProtoJson(m); }
inline const nlohmann::json& ToJson(const nlohmann::json& j) { return j; }
nlohmann::json ToJson(const v1::Camera& c);
nlohmann::json ToJson(const v1::ModelVersion& m);
nlohmann::json ToJson(const v1::Prediction& p);
nlohmann::json ToJson(const v1::VerifyResponse& r);
nlohmann::json ToJson(const v1::DriftResponse& r);
nlohmann::json ToJson(const v1::CompareResponse& r);
nlohmann::json ToJson(const v1::ExtrinsicsResponse& r);
nlohmann::json ToJson(const v1::ExtrinsicsHistory& h);
nlohmann::json ToJson(const v1::UploadRunResponse& r);
nlohmann::json ToJson(const v1::DetectResponse& d);
// The first tracked marker's prediction also at the top level (z_mm, measured_z_mm, ...).
nlohmann::json ToJson(const v1::FramePredictResponse& r);

// A list of messages as one JSON array, each in its ToJson form.
template <typename Repeated>
nlohmann::json JsonArray(const Repeated& items) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& item : items) out.push_back(ToJson(item));
  return out;
}

}  // namespace luxpose
