// ModelService: training, the versions and their aliases, imports, the report, and
// the watch of model events.
#pragma once

#include "luxpose/v1/model_management.pb.h"
#include "luxpose/v1/model_report.pb.h"
#include "luxpose/v1/model_service.grpc.pb.h"
#include "luxpose/v1/model_version.pb.h"
#include "server/domain/cameras.h"
#include "server/domain/training.h"
#include "server/domain/version_manager.h"
#include "server/grpc/gate.h"

namespace luxpose::server {

namespace v1 = ::luxpose::v1;

class ModelService final : public v1::ModelService::Service {
 public:
  ModelService(Training& training, VersionManager& versions, Cameras& cameras,
               const Gate& gate)
      : training_(training), versions_(versions), cameras_(cameras), gate_(gate) {}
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
  Training& training_;
  VersionManager& versions_;
  Cameras& cameras_;  // the cells a watch is limited to
  const Gate& gate_;
};

}  // namespace luxpose::server
