// luxpose::Client: a typed client of the luxpose services over one gRPC channel.
//
// Every call returns a Result carrying the server's status code and message on failure.
// Thread-safe: one Client may be shared by many threads (gRPC stubs are).
#pragma once

#include <grpcpp/grpcpp.h>

#include <chrono>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "common/status.h"
#include "formats/frame_manifest.h"
#include "luxpose/v1/calibration_service.grpc.pb.h"
#include "luxpose/v1/camera.pb.h"
#include "luxpose/v1/detection.pb.h"
#include "luxpose/v1/extrinsics.pb.h"
#include "luxpose/v1/model_management.pb.h"
#include "luxpose/v1/model_report.pb.h"
#include "luxpose/v1/model_service.grpc.pb.h"
#include "luxpose/v1/model_version.pb.h"
#include "luxpose/v1/monitoring.pb.h"
#include "luxpose/v1/monitoring_service.grpc.pb.h"
#include "luxpose/v1/prediction.pb.h"
#include "luxpose/v1/prediction_service.grpc.pb.h"
#include "luxpose/v1/run.pb.h"
#include "model/sample.h"

namespace luxpose {

namespace v1 = ::luxpose::v1;

struct ClientOptions {
  ClientOptions() = default;
  explicit ClientOptions(std::string target_,
                         std::chrono::milliseconds timeout_ = kDefaultTimeout,
                         std::string token_ = "")
      : target(std::move(target_)), timeout(timeout_), token(std::move(token_)) {}
  static constexpr std::chrono::milliseconds kDefaultTimeout{30'000};

  // Any gRPC target: "127.0.0.1:50051", "dns:///luxpose:50051",
  // "ipv4:127.0.0.1:50051,127.0.0.1:50052", ... Calls are balanced round-robin over the
  // addresses it resolves to; Predict and reads are retried on UNAVAILABLE.
  std::string target = "127.0.0.1:50051";
  // Deadline of each call.
  std::chrono::milliseconds timeout = kDefaultTimeout;
  // Samples per streamed UploadRun message.
  size_t upload_batch = 4096;
  // Sent as `authorization: Bearer <token>` on every call when not empty.
  std::string token;
  // PEM contents (not paths). With a CA the channel is TLS; with a certificate and key
  // too, the client presents them (mutual TLS).
  std::string tls_ca;
  std::string tls_cert;
  std::string tls_key;
  // The name to check the server's certificate against, when not the target's host
  // (say "localhost" for a server reached as 127.0.0.1 whose certificate names only
  // localhost).
  std::string tls_server_name;
};

class Client {
 public:
  explicit Client(ClientOptions options);

  Result<v1::Camera> RegisterCamera(const v1::RegisterCameraRequest& req);
  Result<v1::Camera> GetCamera(const std::string& camera_id);
  Result<v1::ListCamerasResponse> ListCameras(const std::string& cell_id = "");
  Result<v1::DeleteCameraResponse> DeleteCamera(const std::string& camera_id);

  // Streams the samples after the header, upload_batch at a time.
  Result<v1::UploadRunResponse> UploadRun(const v1::RunHeader& header,
                                          const std::vector<Sample>& samples);
  // Streams a run of frame stops, one stop per message, reading each stop's files as
  // it goes (a whole run is never in memory). `on_sent`, when given, is called after
  // each stop is written, with the stops sent so far and the total.
  using UploadProgress = std::function<void(size_t sent, size_t total)>;
  Result<v1::UploadRunResponse> UploadFrameRun(const v1::RunHeader& header,
                                               const std::vector<FrameStop>& stops,
                                               const UploadProgress& on_sent = nullptr);
  Result<v1::ListRunsResponse> ListRuns(const std::string& camera_id);
  Result<v1::DeleteRunResponse> DeleteRun(const std::string& camera_id, int64_t run_id);

  Result<v1::ModelVersion> Train(const v1::TrainRequest& req);
  Result<v1::ListModelsResponse> ListModels(const std::string& camera_id);
  Result<v1::ModelVersion> GetModel(const std::string& camera_id, int64_t version);
  Result<v1::ReportResponse> GetReport(const std::string& camera_id, int64_t version);
  Status DeleteModel(const std::string& camera_id, int64_t version);
  // `alias` empty: production.
  Result<v1::AliasState> ActivateModel(const std::string& camera_id, int64_t version,
                                       const std::string& alias = "");
  Result<v1::AliasState> RollbackModel(const std::string& camera_id,
                                       const std::string& alias = "");
  Result<v1::ModelVersion> ImportModel(const std::string& camera_id,
                                       const v1::ModelVersion& model, bool activate);

  // Camera extrinsics: set (pairs, transform or clear), the ones in force, the history,
  // and a rollback of the latest change.
  Result<v1::ExtrinsicsResponse> SetExtrinsics(const v1::SetExtrinsicsRequest& req);
  Result<v1::ExtrinsicsResponse> GetExtrinsics(const std::string& camera_id);
  Result<v1::ExtrinsicsHistory> ListExtrinsics(const std::string& camera_id);
  Result<v1::ExtrinsicsResponse> RollbackExtrinsics(const std::string& camera_id);

  Result<v1::Prediction> Predict(const v1::PredictRequest& req);
  Result<v1::PredictBatchResponse> PredictBatch(const v1::PredictBatchRequest& req);
  Result<v1::DetectResponse> Detect(const std::string& camera_id, const v1::Frame& frame);
  Result<v1::FramePredictResponse> PredictFrame(const v1::FramePredictRequest& req);

  // Not retried: a retry after a lost answer would store the verification twice.
  Result<v1::VerifyResponse> Verify(const v1::VerifyRequest& req);
  Result<v1::DriftResponse> Drift(const std::string& camera_id, int64_t since_unix = 0);
  Result<v1::CompareResponse> Compare(const v1::CompareRequest& req);
  // Not retried: give an idempotency key, and a retry by hand stores nothing twice.
  Result<v1::UploadRunResponse> RunFromVerifications(
      const v1::RunFromVerificationsRequest& req);

  // grpc.health.v1 Check of `service` ("" for the whole server): "SERVING",
  // "NOT_SERVING", ...
  Result<std::string> Health(const std::string& service = "");

  const std::shared_ptr<grpc::Channel>& channel() const { return channel_; }

 private:
  std::unique_ptr<grpc::ClientContext> Context() const;

  ClientOptions options_;
  std::shared_ptr<grpc::Channel> channel_;
  std::unique_ptr<v1::CalibrationService::Stub> calibration_;
  std::unique_ptr<v1::ModelService::Stub> models_;
  std::unique_ptr<v1::PredictionService::Stub> prediction_;
  std::unique_ptr<v1::MonitoringService::Stub> monitoring_;
};

// A model version as the JSON file `models export` writes, and back: its exact proto3
// JSON mapping with ProtoJsonOptions (int64 as strings, NaN as "NaN"), without the
// CLI's rules, so that every value reads back as it was.
std::string ModelToJson(const v1::ModelVersion& model);
Result<v1::ModelVersion> ModelFromJson(const std::string& text);

// A frame holding the encoded bytes of an image file (PNG or JPEG).
Result<v1::Frame> FrameFromFile(const std::string& path);

// luxpose::Status of a gRPC status (same codes), with the reason and metadata of the
// google.rpc.ErrorInfo in its details when it has one.
Status FromGrpc(const grpc::Status& s);

}  // namespace luxpose
