// CalibrationService: cameras, their calibration runs (uploads), detection and
// extrinsics. Each handler checks the caller, translates through wire/, calls the domain.
#pragma once

#include "luxpose/v1/calibration_service.grpc.pb.h"
#include "luxpose/v1/camera.pb.h"
#include "luxpose/v1/detection.pb.h"
#include "luxpose/v1/extrinsics.pb.h"
#include "luxpose/v1/run.pb.h"
#include "server/domain/cameras.h"
#include "server/domain/extrinsics_manager.h"
#include "server/domain/predictor.h"
#include "server/grpc/gate.h"

namespace luxpose::server {

namespace v1 = ::luxpose::v1;

class CalibrationService final : public v1::CalibrationService::Service {
 public:
  CalibrationService(Cameras& cameras, Predictor& predictor,
                     ExtrinsicsManager& extrinsics, const Gate& gate)
      : cameras_(cameras), predictor_(predictor), extrinsics_(extrinsics), gate_(gate) {}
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
  Cameras& cameras_;
  Predictor& predictor_;  // detection, and the stops of frame uploads
  ExtrinsicsManager& extrinsics_;
  const Gate& gate_;
};

}  // namespace luxpose::server
