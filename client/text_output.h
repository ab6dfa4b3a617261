// Text forms of the luxpose messages, as luxposectl prints them without --json: one
// Print* function per message, beside answer_json's ToJson. The layout (column widths,
// digits) is part of the CLI's contract.
#pragma once

#include <fmt/format.h>

#include <cstdio>
#include <iterator>
#include <string>
#include <utility>
#include <vector>

#include "luxpose/v1/camera.pb.h"
#include "luxpose/v1/detection.pb.h"
#include "luxpose/v1/extrinsics.pb.h"
#include "luxpose/v1/model_management.pb.h"
#include "luxpose/v1/model_version.pb.h"
#include "luxpose/v1/monitoring.pb.h"
#include "luxpose/v1/prediction.pb.h"
#include "luxpose/v1/run.pb.h"

namespace luxpose {

// fmt::print to stdout, except that a failed write is not an error, as with printf.
template <typename... T>
void Print(fmt::format_string<T...> format, T&&... args) {
  fmt::memory_buffer text;
  fmt::format_to(std::back_inserter(text), format, std::forward<T>(args)...);
  std::fwrite(text.data(), 1, text.size(), stdout);
}

// "165,200", or "(one range)" for none.
std::string BoundariesText(const google::protobuf::RepeatedField<double>& boundaries);

void PrintCamera(const v1::Camera& c);
void PrintCameras(const v1::ListCamerasResponse& r);
void PrintRuns(const v1::ListRunsResponse& r);
// The stored run of `camera_id` with its rejected rows (named by their source, when the
// client gave one) and, from frames, detections.
void PrintUpload(const v1::UploadRunResponse& r, const std::string& camera_id);
// Per stop sent as frames: frames received, dropped as unsettled, used, found, outliers.
void PrintStopFrames(const v1::UploadRunResponse& r);

// A version in full: each range's fit, the published simple fit, the held-out figures,
// the candidates of the search, the interval's coverage and the lateral notes.
void PrintModel(const v1::ModelVersion& m);
// One line per version with its figures and aliases.
void PrintModels(const v1::ListModelsResponse& r);

// A corrected measurement with its interval, and which of x and y were passed through.
void PrintPrediction(const v1::Prediction& p);
// Its position in the robot's frame (with extrinsics), and which of x and y were
// passed through as measured.
void PrintRobotFrameAndPassThrough(const v1::Prediction& p);
// A stored verification: each live version's answer and error against `true_z`.
void PrintVerification(const v1::VerifyResponse& r, double true_z);
// Per version: live MAE against nested, coverage, spans.
void PrintDrift(const v1::DriftResponse& r);
// production vs shadow (or any two aliases) on the same verifications.
void PrintCompare(const v1::CompareResponse& r);
void PrintExtrinsics(const v1::ExtrinsicsResponse& r);
void PrintExtrinsicsHistory(const v1::ExtrinsicsHistory& h);
// "  95% interval: ..." when the prediction carries one.
void PrintInterval(const v1::Prediction& p);
// Every marker's corrected pose.
void PrintFramePrediction(const v1::FramePredictResponse& r);
void PrintDetections(const v1::DetectResponse& r);

}  // namespace luxpose
