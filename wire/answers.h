// Wire forms of what the domain answers (answers/answers.h): cameras with their aliases,
// uploads, predictions from poses and frames, the calibration report, verifications,
// drift, comparisons and extrinsics, each as the response its RPC sends. Pure
// functions; safe from any thread.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "answers/answers.h"
#include "luxpose/v1/camera.pb.h"
#include "luxpose/v1/extrinsics.pb.h"
#include "luxpose/v1/model_report.pb.h"
#include "luxpose/v1/monitoring.pb.h"
#include "luxpose/v1/prediction.pb.h"
#include "luxpose/v1/run.pb.h"

namespace luxpose::wire {

namespace v1 = ::luxpose::v1;

void ToProto(const CameraView& v, v1::Camera* p);
void ToProto(const UploadOutcome& out, v1::UploadRunResponse* p);
// The answer to `measured`, its smoothing, and its robot frame (mapped from the final
// camera-frame position) when the answer carries extrinsics.
void ToProto(const PredictOutcome& o, const Measurement& measured, v1::Prediction* p);
// Every tracked marker of a frame taken at `lux`, each with its robot frame.
void ToProto(const FramePrediction& f, double lux, v1::FramePredictResponse* p);
// The report: the version with its aliases, and at most wire::kMaxReportSamples of its
// samples (evenly spaced) with what the training predicted for each.
void ToProto(const CalibrationReport& r, const std::map<std::string, int64_t>& aliases,
             v1::ReportResponse* p);
// The stored verification, each answer with its robot frame.
void ToProto(const VerifyOutcome& o, v1::VerifyResponse* p);
void ToProto(const std::string& camera_id, const DriftReport& r, v1::DriftResponse* p);
void ToProto(const std::string& camera_id, const CompareReport& r,
             v1::CompareResponse* p);
// The camera's extrinsics in force (none: none), with their fit's residuals.
void ToProto(const std::string& camera_id, const std::optional<Extrinsics>& e,
             v1::ExtrinsicsResponse* p);
// Every change of the camera's extrinsics, and which is in force.
void ToProto(const std::string& camera_id, const std::vector<ExtrinsicsChange>& history,
             v1::ExtrinsicsHistory* p);

}  // namespace luxpose::wire
