#include "server/grpc/model_service.h"

#include <chrono>
#include <map>
#include <optional>

#include "server/grpc/pages.h"
#include "server/grpc/request_checks.h"
#include "wire/answers.h"
#include "wire/enums.h"
#include "wire/events.h"
#include "wire/limits.h"
#include "wire/model_version.h"

namespace luxpose::server {

using wire::FromProto;
using wire::ToProto;

namespace {

// The method a training forces: by name, by enum, or both when they agree; none.
Result<std::optional<Method>> MethodOf(const v1::TrainRequest& req) {
  std::optional<Method> by_name, by_kind = wire::MethodFrom(req.method_kind());
  if (!req.method().empty()) {
    LUXPOSE_ASSIGN_OR_RETURN(by_name, ParseMethod(req.method()));
  }
  if (req.method_kind() != v1::TRAINING_METHOD_UNSPECIFIED && !by_kind)
    return InvalidArgument("method_kind " + std::to_string(req.method_kind()) +
                           " is unknown; accepted: TRAINING_METHOD_SIMPLE .. _AUTO");
  if (by_name && by_kind && *by_name != *by_kind)
    return InvalidArgument(
        "method and method_kind disagree; give one, or the same twice");
  return by_name ? by_name : by_kind;
}

// The interval scale a training forces, likewise.
Result<std::optional<ScaleKind>> ScaleOf(const v1::TrainRequest& req) {
  std::optional<ScaleKind> by_name,
      by_kind = wire::ScaleKindFrom(req.interval_scale_kind());
  if (!req.interval_scale().empty()) {
    by_name = ParseScaleKind(req.interval_scale());
    if (!by_name)
      return InvalidArgument(
          "interval_scale is not one of constant, z, z2, lux (" +
          std::to_string(req.interval_scale().size()) +
          " characters given); leave it empty to choose by held-out coverage");
  }
  if (req.interval_scale_kind() != v1::INTERVAL_SCALE_KIND_UNSPECIFIED && !by_kind)
    return InvalidArgument("interval_scale_kind " +
                           std::to_string(req.interval_scale_kind()) +
                           " is unknown; accepted: INTERVAL_SCALE_KIND_CONSTANT .. _LUX");
  if (by_name && by_kind && *by_name != *by_kind)
    return InvalidArgument(
        "interval_scale and interval_scale_kind disagree; give one, or the same twice");
  return by_name ? by_name : by_kind;
}

// What the request forces of the training.
Result<TrainChoice> ChoiceOf(const v1::TrainRequest& req) {
  TrainChoice choice;
  LUXPOSE_ASSIGN_OR_RETURN(choice.method, MethodOf(req));
  if (!req.features().empty()) {
    LUXPOSE_ASSIGN_OR_RETURN(
        choice.features,
        FeatureSet::FromNames({req.features().begin(), req.features().end()}));
  }
  LUXPOSE_ASSIGN_OR_RETURN(choice.interval_scale, ScaleOf(req));
  LUXPOSE_ASSIGN_OR_RETURN(choice.confidence, ConfidenceOf(req.confidence()));
  return choice;
}

}  // namespace

grpc::Status ModelService::Train(grpc::ServerContext* ctx, const v1::TrainRequest* req,
                                 v1::ModelVersion* resp) {
  LUXPOSE_GRPC_RETURN_IF_ERROR(gate_.Check(ctx, Permission::kTrain, req->camera_id()));
  std::optional<std::vector<double>> boundaries;
  if (req->has_boundaries()) {
    boundaries.emplace(req->boundaries().boundaries_lux().begin(),
                       req->boundaries().boundaries_lux().end());
  }
  std::vector<int64_t> runs(req->run_ids().begin(), req->run_ids().end());
  auto choice = ChoiceOf(*req);
  if (!choice.ok()) return ToGrpc(choice.status());
  if (req->activate() && req->activate_if_better()) {
    return ToGrpc(InvalidArgument("give activate or activate_if_better, not both",
                                  ErrorInfo{"ACTIVATE_AND_ACTIVATE_IF_BETTER", {}}));
  }
  const Activation activation = req->activate_if_better() ? Activation::kIfBetter
                                : req->activate()         ? Activation::kYes
                                                          : Activation::kNo;
  auto trained = training_.Train(
      req->camera_id(), runs, boundaries, activation,
      [ctx] { return ctx->IsCancelled(); }, *choice);
  if (!trained.ok()) return ToGrpc(trained.status());
  ToProto(*trained->model, versions_.Aliases(req->camera_id()), resp);
  if (trained->verdict) {
    resp->mutable_activation()->set_activated(trained->verdict->activate);
    resp->mutable_activation()->set_reason(trained->verdict->why);
  }
  return grpc::Status::OK;
}

grpc::Status ModelService::ListModels(grpc::ServerContext* ctx,
                                      const v1::ListModelsRequest* req,
                                      v1::ListModelsResponse* resp) {
  LUXPOSE_GRPC_RETURN_IF_ERROR(gate_.Check(ctx, Permission::kRead, req->camera_id()));
  auto page = ParsePage(req->page_size(), req->page_token());
  if (!page.ok()) return ToGrpc(page.status());
  auto models = versions_.List(req->camera_id());
  if (!models.ok()) return ToGrpc(models.status());
  auto aliases = versions_.Aliases(req->camera_id());
  resp->set_next_page_token(FillPage(
      *models, *page, [](const ModelVersion& m) { return m.version; },
      [&](const ModelVersion& m, v1::ModelVersion* p) { ToProto(m, aliases, p); },
      resp->mutable_versions()));
  return grpc::Status::OK;
}

grpc::Status ModelService::GetModel(grpc::ServerContext* ctx,
                                    const v1::GetModelRequest* req,
                                    v1::ModelVersion* resp) {
  LUXPOSE_GRPC_RETURN_IF_ERROR(gate_.Check(ctx, Permission::kRead, req->camera_id()));
  auto model = versions_.Get(req->camera_id(), req->version());
  if (!model.ok()) return ToGrpc(model.status());
  ToProto(**model, versions_.Aliases(req->camera_id()), resp);
  return grpc::Status::OK;
}

grpc::Status ModelService::GetReport(grpc::ServerContext* ctx,
                                     const v1::ReportRequest* req,
                                     v1::ReportResponse* resp) {
  LUXPOSE_GRPC_RETURN_IF_ERROR(gate_.Check(ctx, Permission::kRead, req->camera_id()));
  auto report = training_.Report(req->camera_id(), req->version());
  if (!report.ok()) return ToGrpc(report.status());
  ToProto(*report, versions_.Aliases(req->camera_id()), resp);
  return grpc::Status::OK;
}

grpc::Status ModelService::DeleteModel(grpc::ServerContext* ctx,
                                       const v1::DeleteModelRequest* req,
                                       v1::DeleteModelResponse*) {
  LUXPOSE_GRPC_RETURN_IF_ERROR(gate_.Check(ctx, Permission::kTrain, req->camera_id()));
  return ToGrpc(versions_.Delete(req->camera_id(), req->version()));
}

grpc::Status ModelService::ActivateModel(grpc::ServerContext* ctx,
                                         const v1::ActivateModelRequest* req,
                                         v1::AliasState* resp) {
  LUXPOSE_GRPC_RETURN_IF_ERROR(gate_.Check(ctx, Permission::kActivate, req->camera_id()));
  auto move = versions_.Activate(req->camera_id(), req->version(), req->alias());
  if (!move.ok()) return ToGrpc(move.status());
  ToProto(*move, resp);
  return grpc::Status::OK;
}

grpc::Status ModelService::RollbackModel(grpc::ServerContext* ctx,
                                         const v1::RollbackModelRequest* req,
                                         v1::AliasState* resp) {
  LUXPOSE_GRPC_RETURN_IF_ERROR(gate_.Check(ctx, Permission::kActivate, req->camera_id()));
  auto move = versions_.Rollback(req->camera_id(), req->alias());
  if (!move.ok()) return ToGrpc(move.status());
  ToProto(*move, resp);
  return grpc::Status::OK;
}

grpc::Status ModelService::ImportModel(grpc::ServerContext* ctx,
                                       const v1::ImportModelRequest* req,
                                       v1::ModelVersion* resp) {
  LUXPOSE_GRPC_RETURN_IF_ERROR(gate_.Check(ctx, Permission::kTrain, req->camera_id()));
  if (req->activate())
    LUXPOSE_GRPC_RETURN_IF_ERROR(
        gate_.Check(ctx, Permission::kActivate, req->camera_id()));
  if (const size_t bytes = req->model().ByteSizeLong(); bytes > wire::kMaxImportBytes) {
    return ToGrpc(InvalidArgument(
        "the version is " + std::to_string(bytes) + " bytes; accepted: at most " +
        std::to_string(wire::kMaxImportBytes) + " (a trained one is far smaller)"));
  }
  auto domain = FromProto(req->model());
  if (!domain.ok()) return ToGrpc(domain.status());
  auto model =
      training_.Import(req->camera_id(), std::move(domain).value(), req->activate());
  if (!model.ok()) return ToGrpc(model.status());
  ToProto(**model, versions_.Aliases(req->camera_id()), resp);
  return grpc::Status::OK;
}

namespace {

// Which events a WatchModels stream shows: those of the camera or cell it names, and
// only of cameras in the token's cells (`visible`, empty: every cell). Each camera is
// judged by its own cell, remembered from its earlier events, so that the deletion of a
// camera (whose cell the server then no longer holds) reaches only its cell's watchers.
class WatchFilter {
 public:
  WatchFilter(Cameras& cameras, const v1::WatchModelsRequest& req,
              std::vector<std::string> visible)
      : cameras_(cameras), req_(req), visible_(std::move(visible)) {}

  bool operator()(const ModelEvent& e) {
    if (!req_.camera_id().empty() && e.camera_id != req_.camera_id()) return false;
    if (req_.cell_id().empty() && visible_.empty()) return true;
    const std::string cell = CellOf(e);
    // A camera id may come back in another cell once deleted.
    if (e.kind == ModelEvent::kCameraDeleted) cells_.erase(e.camera_id);
    if (!req_.cell_id().empty() && cell != req_.cell_id()) return false;
    return visible_.empty() ||
           std::find(visible_.begin(), visible_.end(), cell) != visible_.end();
  }

 private:
  const std::string& CellOf(const ModelEvent& e) {
    auto it = cells_.find(e.camera_id);
    if (it != cells_.end()) return it->second;
    std::optional<std::string> cell = cameras_.CellOfKnown(e.camera_id);
    // A camera never seen and gone now: its cell is unknown, and matches no cell.
    if (!cell) cell = e.kind == ModelEvent::kCameraDeleted ? "\n(unknown)" : "";
    return cells_.emplace(e.camera_id, *cell).first->second;
  }

  Cameras& cameras_;
  const v1::WatchModelsRequest& req_;
  const std::vector<std::string> visible_;
  std::map<std::string, std::string> cells_;
};

}  // namespace

grpc::Status ModelService::WatchModels(grpc::ServerContext* ctx,
                                       const v1::WatchModelsRequest* req,
                                       grpc::ServerWriter<v1::ModelEvent>* writer) {
  LUXPOSE_GRPC_RETURN_IF_ERROR(
      gate_.Check(ctx, Permission::kWatch, req->camera_id(), req->cell_id()));
  if (req->camera_id().empty() && req->cell_id().empty() &&
      !gate_.VisibleCells(ctx).empty()) {
    return ToGrpc(
        Status(Code::kPermissionDenied,
               "this token is limited to some cells: name a camera or a cell to watch"));
  }
  // Subscribe before reading the current state, so that no move falls in between.
  auto sub = versions_.events().Subscribe();
  auto current = training_.CurrentAliases(req->camera_id(), req->cell_id());
  if (!current.ok()) return ToGrpc(current.status());
  WatchFilter shown(cameras_, *req, gate_.VisibleCells(ctx));
  v1::ModelEvent event;
  for (const auto& a : *current) {
    ModelEvent e{ModelEvent::kAliasCurrent, a.camera_id, a.alias, a.version, 0, 0};
    if (!shown(e)) continue;
    event.Clear();
    ToProto(e, &event);
    if (!writer->Write(event)) return grpc::Status::OK;
  }
  event.Clear();
  event.set_kind(v1::ModelEvent::SYNCED);
  if (!writer->Write(event)) return grpc::Status::OK;

  ModelEvent e;
  while (!ctx->IsCancelled() && !sub->closed()) {
    if (!sub->Next(&e, std::chrono::milliseconds(200)) || !shown(e)) continue;
    event.Clear();
    ToProto(e, &event);
    if (!writer->Write(event)) break;
  }
  return sub->closed()
             ? grpc::Status(grpc::StatusCode::UNAVAILABLE, "server is shutting down")
             : grpc::Status::OK;
}

}  // namespace luxpose::server
