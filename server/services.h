// The gRPC services: each handler translates protobuf to the domain, calls the Engine,
// and maps the result back. No logic of the method lives here.
#pragma once

#include "luxpose/v1/luxpose.grpc.pb.h"
#include "server/engine.h"
#include "server/gate.h"

namespace luxpose::server {

namespace v1 = ::luxpose::v1;

class CalibrationService final : public v1::CalibrationService::Service {
 public:
  CalibrationService(Engine& engine, const Gate& gate) : engine_(engine), gate_(gate) {}
  grpc::Status RegisterCamera(grpc::ServerContext*, const v1::RegisterCameraRequest* req,
                              v1::Camera* resp) override;
  grpc::Status GetCamera(grpc::ServerContext*, const v1::GetCameraRequest* req,
                         v1::Camera* resp) override;
  grpc::Status ListCameras(grpc::ServerContext*, const v1::ListCamerasRequest* req,
                           v1::ListCamerasResponse* resp) override;
  grpc::Status DeleteCamera(grpc::ServerContext*, const v1::DeleteCameraRequest* req,
                            v1::DeleteCameraResponse* resp) override;
  grpc::Status UploadRun(grpc::ServerContext*,
                         grpc::ServerReader<v1::UploadRunRequest>* reader,
                         v1::UploadRunResponse* resp) override;
  grpc::Status ListRuns(grpc::ServerContext*, const v1::ListRunsRequest* req,
                        v1::ListRunsResponse* resp) override;
  grpc::Status DeleteRun(grpc::ServerContext*, const v1::DeleteRunRequest* req,
                         v1::DeleteRunResponse* resp) override;
  grpc::Status Detect(grpc::ServerContext*, const v1::DetectRequest* req,
                      v1::DetectResponse* resp) override;
  grpc::Status SetExtrinsics(grpc::ServerContext* ctx,
                             const v1::SetExtrinsicsRequest* req,
                             v1::ExtrinsicsResponse* resp) override;
  grpc::Status GetExtrinsics(grpc::ServerContext* ctx, const v1::ExtrinsicsRequest* req,
                             v1::ExtrinsicsResponse* resp) override;
  grpc::Status ListExtrinsics(grpc::ServerContext* ctx, const v1::ExtrinsicsRequest* req,
                              v1::ExtrinsicsHistory* resp) override;
  grpc::Status RollbackExtrinsics(grpc::ServerContext* ctx,
                                  const v1::ExtrinsicsRequest* req,
                                  v1::ExtrinsicsResponse* resp) override;

 private:
  Engine& engine_;
  const Gate& gate_;
};

class ModelService final : public v1::ModelService::Service {
 public:
  ModelService(Engine& engine, const Gate& gate) : engine_(engine), gate_(gate) {}
  grpc::Status Train(grpc::ServerContext*, const v1::TrainRequest* req,
                     v1::ModelVersion* resp) override;
  grpc::Status ListModels(grpc::ServerContext*, const v1::ListModelsRequest* req,
                          v1::ListModelsResponse* resp) override;
  grpc::Status GetReport(grpc::ServerContext*, const v1::ReportRequest* req,
                         v1::ReportResponse* resp) override;
  grpc::Status GetModel(grpc::ServerContext*, const v1::GetModelRequest* req,
                        v1::ModelVersion* resp) override;
  grpc::Status DeleteModel(grpc::ServerContext*, const v1::DeleteModelRequest* req,
                           v1::DeleteModelResponse* resp) override;
  grpc::Status ActivateModel(grpc::ServerContext*, const v1::ActivateModelRequest* req,
                             v1::AliasState* resp) override;
  grpc::Status RollbackModel(grpc::ServerContext*, const v1::RollbackModelRequest* req,
                             v1::AliasState* resp) override;
  grpc::Status ImportModel(grpc::ServerContext*, const v1::ImportModelRequest* req,
                           v1::ModelVersion* resp) override;
  // Ends with UNAVAILABLE when the server shuts down, so that watchers reconnect.
  grpc::Status WatchModels(grpc::ServerContext*, const v1::WatchModelsRequest* req,
                           grpc::ServerWriter<v1::ModelEvent>* writer) override;

 private:
  Engine& engine_;
  const Gate& gate_;
};

// Predict and PredictStream, the hot path, use the callback API (see docs/benchmarks.md,
// "Threading" for the measurements behind it); the rest are synchronous handlers.
class PredictionService final
    : public v1::PredictionService::WithCallbackMethod_Predict<
          v1::PredictionService::WithCallbackMethod_PredictStream<
              v1::PredictionService::Service>> {
 public:
  PredictionService(Engine& engine, const Gate& gate, int frame_window)
      : engine_(engine), gate_(gate), frame_window_(frame_window) {}
  grpc::ServerUnaryReactor* Predict(grpc::CallbackServerContext* ctx,
                                    const v1::PredictRequest* req,
                                    v1::Prediction* resp) override;
  grpc::Status PredictBatch(grpc::ServerContext*, const v1::PredictBatchRequest* req,
                            v1::PredictBatchResponse* resp) override;
  // A failing request ends the stream with its status.
  grpc::ServerBidiReactor<v1::PredictRequest, v1::Prediction>* PredictStream(
      grpc::CallbackServerContext* ctx) override;
  grpc::Status PredictFrame(grpc::ServerContext*, const v1::FramePredictRequest* req,
                            v1::FramePredictResponse* resp) override;

  // Frames are worked on concurrently (up to frame_window at once) and answered in
  // order.
  grpc::Status PredictFrameStream(
      grpc::ServerContext*,
      grpc::ServerReaderWriter<v1::FramePredictResponse, v1::FramePredictRequest>* stream)
      override;

 private:
  // The answer to one request, for Predict and each message of PredictStream, in the
  // camera's frame; `extrinsics` gets the camera's extrinsics it was made with (null:
  // none), for the robot frame to be added once the answer is final.
  grpc::Status Answer(const grpc::ServerContextBase* ctx, const v1::PredictRequest& req,
                      v1::Prediction* resp, ExtrinsicsHandle* extrinsics) const;

  Engine& engine_;
  const Gate& gate_;
  int frame_window_;
};

// Live verification: measurements of known truth answered by every live version and
// stored, and the drift of each version they reveal.
class MonitoringService final : public v1::MonitoringService::Service {
 public:
  MonitoringService(Engine& engine, const Gate& gate) : engine_(engine), gate_(gate) {}
  grpc::Status Verify(grpc::ServerContext* ctx, const v1::VerifyRequest* req,
                      v1::VerifyResponse* resp) override;
  grpc::Status Drift(grpc::ServerContext* ctx, const v1::DriftRequest* req,
                     v1::DriftResponse* resp) override;
  grpc::Status Compare(grpc::ServerContext* ctx, const v1::CompareRequest* req,
                       v1::CompareResponse* resp) override;
  grpc::Status RunFromVerifications(grpc::ServerContext* ctx,
                                    const v1::RunFromVerificationsRequest* req,
                                    v1::UploadRunResponse* resp) override;

 private:
  Engine& engine_;
  const Gate& gate_;
};

// The no-op baseline: Echo answers with the measurement unchanged, doing no work beyond
// authentication. Callback API, like the prediction hot path.
class DiagnosticsService final : public v1::DiagnosticsService::CallbackService {
 public:
  explicit DiagnosticsService(const Gate& gate) : gate_(gate) {}
  grpc::ServerUnaryReactor* Echo(grpc::CallbackServerContext* ctx,
                                 const v1::PredictRequest* req,
                                 v1::Prediction* resp) override;
  grpc::ServerBidiReactor<v1::PredictRequest, v1::Prediction>* EchoStream(
      grpc::CallbackServerContext* ctx) override;

 private:
  const Gate& gate_;
};

}  // namespace luxpose::server
