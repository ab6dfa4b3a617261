#include "server/services.h"

#include <algorithm>
#include <chrono>
#include <deque>
#include <functional>
#include <future>
#include <map>
#include <mutex>
#include <optional>

#include "common/text.h"
#include "server/answer_each_reactor.h"
#include "server/frame_stream_filter.h"
#include "server/pages.h"
#include "server/status_map.h"
#include "server/stream_filter.h"
#include "wire/camera.h"
#include "wire/events.h"
#include "wire/extrinsics.h"
#include "wire/limits.h"
#include "wire/model_version.h"
#include "wire/prediction.h"
#include "wire/sample.h"
#include "wire/verification.h"
#include "wire/vision.h"

namespace luxpose::server {

// Authenticates and authorizes the call, or answers with why not.
#define GUARD(permission, ...)                                            \
  do {                                                                    \
    Status _gate = gate_.Check(ctx, Permission::permission, __VA_ARGS__); \
    if (!_gate.ok()) return ToGrpc(_gate);                                \
  } while (0)

namespace {

using wire::FromProto;
using wire::ToProto;

// The engine's answers are domain values from the layers below bundled with where the
// camera's aliases point: the wire converts the parts.
void ToProto(const CameraView& v, v1::Camera* p) {
  ToProto(v.camera, v.serving_version, v.aliases, p);
}

void ToProto(const PredictOutcome& o, const Measurement& measured, v1::Prediction* p) {
  ToProto(o.correction, o.version, measured, p);
  if (o.extrinsics) wire::AddRobotFrame(*o.extrinsics, p);
}

void ToProto(const FramePrediction& f, double lux, v1::FramePredictResponse* p) {
  for (const MarkerCorrection& m : f.markers) {
    v1::MarkerPrediction* marker = p->add_markers();
    ToProto(m.pose, m.outcome.correction, m.outcome.version, lux, marker);
    if (m.outcome.extrinsics)
      wire::AddRobotFrame(*m.outcome.extrinsics, marker->mutable_prediction());
  }
  p->set_rejected_candidates(f.rejected_candidates);
  p->set_found(!f.markers.empty());
}

// A request's confidence: 0 is the default; anything else must lie in (0, 1).
Result<double> ConfidenceOf(double requested) {
  if (requested == 0) return kDefaultConfidence;
  if (!(requested > 0 && requested < 1)) {
    return InvalidArgument("confidence " + ShowNumber(requested, 6) +
                           " is outside (0, 1); give e.g. 0.95, or 0 for the default");
  }
  return requested;
}

// An interval asked for explicitly that the version cannot give is an error; the
// default one is simply left out.
Status RequireInterval(const PredictOutcome& out, double requested) {
  if (requested == 0 || out.correction.has_interval) return Status();
  return FailedPrecondition("version " + std::to_string(out.version) + " cannot give a " +
                            std::to_string(requested * 100) +
                            "% interval: that needs at least " +
                            std::to_string(ResidualsNeeded(requested)) +
                            " held-out residuals; lower the confidence");
}

}  // namespace

grpc::Status CalibrationService::RegisterCamera(grpc::ServerContext* ctx,
                                                const v1::RegisterCameraRequest* req,
                                                v1::Camera* resp) {
  GUARD(kManageCameras, "",
        req->camera().cell_id().empty() ? "(none)" : req->camera().cell_id());
  const v1::Camera& p = req->camera();
  if (Status s = wire::CheckEnums(p); !s.ok()) return ToGrpc(s);
  Camera c = FromProto(p);
  if (req->single_range()) {
    if (p.boundaries_lux_size() > 0) {
      return ToGrpc(InvalidArgument(
          "single_range is set but boundaries_lux is not empty; give one or the other"));
    }
    c.boundaries_lux.clear();
  }
  auto view = engine_.RegisterCamera(std::move(c));
  if (!view.ok()) return ToGrpc(view.status());
  ToProto(*view, resp);
  return grpc::Status::OK;
}

grpc::Status CalibrationService::GetCamera(grpc::ServerContext* ctx,
                                           const v1::GetCameraRequest* req,
                                           v1::Camera* resp) {
  GUARD(kRead, req->camera_id());
  auto view = engine_.GetCamera(req->camera_id());
  if (!view.ok()) return ToGrpc(view.status());
  ToProto(*view, resp);
  return grpc::Status::OK;
}

grpc::Status CalibrationService::ListCameras(grpc::ServerContext* ctx,
                                             const v1::ListCamerasRequest* req,
                                             v1::ListCamerasResponse* resp) {
  GUARD(kRead, "", req->cell_id());
  auto page = ParseNamePage(req->page_size(), req->page_token());
  if (!page.ok()) return ToGrpc(page.status());
  auto views = engine_.ListCameras(req->cell_id());
  if (!views.ok()) return ToGrpc(views.status());
  // Pages follow byte order, whatever collation the database sorts with.
  std::sort(views->begin(), views->end(), [](const CameraView& a, const CameraView& b) {
    return a.camera.id < b.camera.id;
  });
  std::vector<std::string> visible = gate_.VisibleCells(ctx);
  auto shown = [&](const CameraView& v) {
    return v.camera.id > page->after &&
           (visible.empty() ||
            std::find(visible.begin(), visible.end(), v.camera.cell_id) != visible.end());
  };
  resp->set_next_page_token(FillPageAfter(
      *views, page->size, shown, [](const CameraView& v) { return v.camera.id; },
      [](const CameraView& v, v1::Camera* p) { ToProto(v, p); },
      resp->mutable_cameras()));
  return grpc::Status::OK;
}

grpc::Status CalibrationService::DeleteCamera(grpc::ServerContext* ctx,
                                              const v1::DeleteCameraRequest* req,
                                              v1::DeleteCameraResponse* resp) {
  GUARD(kManageCameras, req->camera_id());
  auto d = engine_.DeleteCamera(req->camera_id());
  if (!d.ok()) return ToGrpc(d.status());
  ToProto(*d, resp);
  return grpc::Status::OK;
}

namespace {

// How many frames the client drops at the start of each stop; none set: the server
// finds the settled frames.
std::optional<int> DropFirst(const v1::RunHeader& header) {
  if (!header.has_drop_first_frames()) return std::nullopt;
  return header.drop_first_frames();
}

// Adds a batch of an upload, measuring the stops sent as frames now, as they arrive:
// only their poses are kept, not their frames.
Status AddBatch(Engine& engine, const v1::RunHeader& header, const v1::SampleBatch& batch,
                RunUpload& upload) {
  for (const v1::Sample& p : batch.samples()) {
    Sample s = FromProto(p);
    std::optional<FieldError> problem;
    if (p.frames_size() > 0) {
      std::vector<vision::FrameView> frames;
      for (const v1::Frame& f : p.frames()) frames.push_back(FromProto(f));
      LUXPOSE_ASSIGN_OR_RETURN(
          problem, engine.MeasureStop(header.camera_id(), frames, DropFirst(header), s));
    }
    LUXPOSE_RETURN_IF_ERROR(upload.Add(std::move(s), problem));
  }
  return Status::Ok();
}

// The end of an upload: the client's count of samples sent must be what arrived.
Status CheckEnd(const v1::RunEnd& end, const RunUpload& upload) {
  if (end.samples_sent() == static_cast<int64_t>(upload.rows())) return Status::Ok();
  return InvalidArgument("end.samples_sent is " + std::to_string(end.samples_sent()) +
                         " but " + std::to_string(upload.rows()) +
                         " samples arrived; nothing stored");
}

// Why an upload whose stream ended without its end message stores nothing.
Status Unfinished(const RunUpload& upload) {
  LUXPOSE_RETURN_IF_ERROR(upload.Rejection());
  return Aborted(
      "the UploadRun stream ended without its end message (end.samples_sent), so the run "
      "is incomplete and nothing is stored; a message the server could not parse ends a "
      "stream the same way. Send the whole run again, closing it with end");
}

void ToProto(const UploadOutcome& out, v1::UploadRunResponse* resp) {
  resp->set_run_id(out.run.id);
  resp->set_accepted(static_cast<int64_t>(out.accepted));
  resp->set_rejected(static_cast<int64_t>(out.rejected));
  resp->set_replayed(out.replayed);
  for (const auto& p : out.problems) ToProto(p, resp->add_errors());
  for (const DetectedStop& stop : out.detected) ToProto(stop, resp->add_detections());
}

}  // namespace

grpc::Status CalibrationService::UploadRun(
    grpc::ServerContext* ctx, grpc::ServerReader<v1::UploadRunRequest>* reader,
    v1::UploadRunResponse* resp) {
  v1::UploadRunRequest msg;
  if (!reader->Read(&msg))
    return ToGrpc(InvalidArgument(
        "UploadRun stream ended before a header could be read: it was empty, or its "
        "first "
        "message was not a parseable UploadRunRequest; send a header first"));
  if (!msg.has_header()) {
    return ToGrpc(InvalidArgument(
        "the first UploadRun message must be a header (camera_id, note, ...)"));
  }
  const v1::RunHeader header = msg.header();
  GUARD(kUpload, header.camera_id());
  auto prior = engine_.PriorUpload(header.camera_id(), header.idempotency_key());
  if (!prior.ok()) return ToGrpc(prior.status());
  if (*prior) {
    ToProto(**prior, resp);
    return grpc::Status::OK;
  }
  auto upload = engine_.BeginUpload(
      header.camera_id(), {header.note(), header.source_file(), header.idempotency_key()},
      header.skip_invalid());
  if (!upload.ok()) return ToGrpc(upload.status());
  // Samples are stored as they arrive, invisibly; returning before Finish deletes them.
  bool ended = false;
  while (reader->Read(&msg)) {
    if (ended) {
      return ToGrpc(
          InvalidArgument("nothing may follow the end message of an UploadRun"));
    }
    if (msg.has_end()) {
      if (Status s = CheckEnd(msg.end(), **upload); !s.ok()) return ToGrpc(s);
      ended = true;
    } else if (!msg.has_samples()) {
      return ToGrpc(InvalidArgument(
          "UploadRun takes one header, then only sample batches, then one end message"));
    } else if (Status s = AddBatch(engine_, header, msg.samples(), **upload); !s.ok()) {
      return ToGrpc(s);
    }
  }
  if (ctx->IsCancelled()) {
    return ToGrpc(Status(Code::kCancelled,
                         "the upload was cancelled before it ended; nothing stored"));
  }
  if (!ended) return ToGrpc(Unfinished(**upload));
  auto out = (*upload)->Finish();
  if (!out.ok()) return ToGrpc(out.status());
  ToProto(*out, resp);
  return grpc::Status::OK;
}

grpc::Status CalibrationService::ListRuns(grpc::ServerContext* ctx,
                                          const v1::ListRunsRequest* req,
                                          v1::ListRunsResponse* resp) {
  GUARD(kRead, req->camera_id());
  auto page = ParsePage(req->page_size(), req->page_token());
  if (!page.ok()) return ToGrpc(page.status());
  auto runs = engine_.ListRuns(req->camera_id());
  if (!runs.ok()) return ToGrpc(runs.status());
  resp->set_next_page_token(FillPage(
      *runs, *page, [](const Run& r) { return r.id; },
      [](const Run& r, v1::Run* p) { ToProto(r, p); }, resp->mutable_runs()));
  return grpc::Status::OK;
}

grpc::Status CalibrationService::DeleteRun(grpc::ServerContext* ctx,
                                           const v1::DeleteRunRequest* req,
                                           v1::DeleteRunResponse* resp) {
  GUARD(kUpload, req->camera_id());
  auto n = engine_.DeleteRun(req->camera_id(), req->run_id());
  if (!n.ok()) return ToGrpc(n.status());
  resp->set_samples_deleted(*n);
  return grpc::Status::OK;
}

grpc::Status CalibrationService::Detect(grpc::ServerContext* ctx,
                                        const v1::DetectRequest* req,
                                        v1::DetectResponse* resp) {
  GUARD(kRead, req->camera_id());
  auto start = std::chrono::steady_clock::now();
  auto d = engine_.Detect(req->camera_id(), FromProto(req->frame()));
  if (!d.ok()) return ToGrpc(d.status());
  ToProto(*d, resp);
  resp->set_detect_ms(
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
          .count());
  return grpc::Status::OK;
}

namespace {

void ToProto(const std::string& camera_id, const std::optional<Extrinsics>& e,
             v1::ExtrinsicsResponse* resp) {
  resp->set_camera_id(camera_id);
  if (!e) return;
  ToProto(*e, resp->mutable_extrinsics());
  for (double r : e->residuals_mm) resp->add_residuals_mm(r);
}

}  // namespace

grpc::Status CalibrationService::SetExtrinsics(grpc::ServerContext* ctx,
                                               const v1::SetExtrinsicsRequest* req,
                                               v1::ExtrinsicsResponse* resp) {
  GUARD(kActivate, req->camera_id());
  const std::string who = gate_.CallerName(ctx);
  Result<std::optional<Extrinsics>> out = InvalidArgument(
      "say how: pairs (point pairs to fit), transform (a rotation and translation) or "
      "clear");
  if (req->has_pairs()) {
    out = engine_.FitExtrinsics(req->camera_id(), FromProto(req->pairs()),
                                req->with_scale(), who);
  } else if (req->has_transform()) {
    auto t = FromProto(req->transform());
    if (!t.ok()) return ToGrpc(t.status());
    out = engine_.SetExtrinsics(req->camera_id(), *t, who);
  } else if (req->has_clear()) {
    out = engine_.SetExtrinsics(req->camera_id(), std::nullopt, who);
  }
  if (!out.ok()) return ToGrpc(out.status());
  ToProto(req->camera_id(), *out, resp);
  return grpc::Status::OK;
}

grpc::Status CalibrationService::GetExtrinsics(grpc::ServerContext* ctx,
                                               const v1::ExtrinsicsRequest* req,
                                               v1::ExtrinsicsResponse* resp) {
  GUARD(kRead, req->camera_id());
  auto e = engine_.GetExtrinsics(req->camera_id());
  if (!e.ok()) return ToGrpc(e.status());
  ToProto(req->camera_id(), *e, resp);
  return grpc::Status::OK;
}

grpc::Status CalibrationService::ListExtrinsics(grpc::ServerContext* ctx,
                                                const v1::ExtrinsicsRequest* req,
                                                v1::ExtrinsicsHistory* resp) {
  GUARD(kRead, req->camera_id());
  auto history = engine_.ExtrinsicsHistory(req->camera_id());
  if (!history.ok()) return ToGrpc(history.status());
  resp->set_camera_id(req->camera_id());
  for (const ExtrinsicsChange& c : *history) {
    ToProto(c, resp->add_changes());
    if (!c.rolled_back) resp->set_current_id(c.cleared ? 0 : c.id);
  }
  return grpc::Status::OK;
}

grpc::Status CalibrationService::RollbackExtrinsics(grpc::ServerContext* ctx,
                                                    const v1::ExtrinsicsRequest* req,
                                                    v1::ExtrinsicsResponse* resp) {
  GUARD(kActivate, req->camera_id());
  auto e = engine_.RollbackExtrinsics(req->camera_id());
  if (!e.ok()) return ToGrpc(e.status());
  ToProto(req->camera_id(), *e, resp);
  return grpc::Status::OK;
}

grpc::Status ModelService::Train(grpc::ServerContext* ctx, const v1::TrainRequest* req,
                                 v1::ModelVersion* resp) {
  GUARD(kTrain, req->camera_id());
  std::optional<std::vector<double>> boundaries;
  if (req->has_boundaries()) {
    boundaries.emplace(req->boundaries().boundaries_lux().begin(),
                       req->boundaries().boundaries_lux().end());
  }
  std::vector<int64_t> runs(req->run_ids().begin(), req->run_ids().end());
  TrainChoice choice;
  if (!req->method().empty()) {
    auto method = ParseMethod(req->method());
    if (!method.ok()) return ToGrpc(method.status());
    choice.method = *method;
  }
  if (!req->features().empty()) {
    auto features =
        FeatureSet::FromNames({req->features().begin(), req->features().end()});
    if (!features.ok()) return ToGrpc(features.status());
    choice.features = *features;
  }
  if (!req->interval_scale().empty()) {
    auto scale = ParseScaleKind(req->interval_scale());
    if (!scale) {
      return ToGrpc(InvalidArgument(
          "interval_scale is not one of constant, z, z2, lux (" +
          std::to_string(req->interval_scale().size()) +
          " characters given); leave it empty to choose by held-out coverage"));
    }
    choice.interval_scale = *scale;
  }
  auto confidence = ConfidenceOf(req->confidence());
  if (!confidence.ok()) return ToGrpc(confidence.status());
  choice.confidence = *confidence;
  auto model = engine_.Train(
      req->camera_id(), runs, boundaries, req->activate(),
      [ctx] { return ctx->IsCancelled(); }, choice);
  if (!model.ok()) return ToGrpc(model.status());
  ToProto(**model, engine_.versions().Aliases(req->camera_id()), resp);
  return grpc::Status::OK;
}

grpc::Status ModelService::ListModels(grpc::ServerContext* ctx,
                                      const v1::ListModelsRequest* req,
                                      v1::ListModelsResponse* resp) {
  GUARD(kRead, req->camera_id());
  auto page = ParsePage(req->page_size(), req->page_token());
  if (!page.ok()) return ToGrpc(page.status());
  auto models = engine_.versions().List(req->camera_id());
  if (!models.ok()) return ToGrpc(models.status());
  auto aliases = engine_.versions().Aliases(req->camera_id());
  resp->set_next_page_token(FillPage(
      *models, *page, [](const ModelVersion& m) { return m.version; },
      [&](const ModelVersion& m, v1::ModelVersion* p) { ToProto(m, aliases, p); },
      resp->mutable_versions()));
  return grpc::Status::OK;
}

grpc::Status ModelService::GetModel(grpc::ServerContext* ctx,
                                    const v1::GetModelRequest* req,
                                    v1::ModelVersion* resp) {
  GUARD(kRead, req->camera_id());
  auto model = engine_.versions().Get(req->camera_id(), req->version());
  if (!model.ok()) return ToGrpc(model.status());
  ToProto(**model, engine_.versions().Aliases(req->camera_id()), resp);
  return grpc::Status::OK;
}

grpc::Status ModelService::GetReport(grpc::ServerContext* ctx,
                                     const v1::ReportRequest* req,
                                     v1::ReportResponse* resp) {
  GUARD(kRead, req->camera_id());
  auto report = engine_.Report(req->camera_id(), req->version());
  if (!report.ok()) return ToGrpc(report.status());
  const ModelVersion& m = *report->model;
  ToProto(m, engine_.versions().Aliases(req->camera_id()), resp->mutable_model());
  for (double b : report->fixed_boundaries) resp->add_fixed_boundaries_lux(b);
  const double confidence =
      m.interval.confidence > 0 ? m.interval.confidence : kDefaultConfidence;
  const size_t n = report->samples.size();
  const size_t stride = (n + wire::kMaxReportSamples - 1) / wire::kMaxReportSamples;
  resp->set_samples_total(static_cast<int64_t>(n));
  for (size_t i = 0; i < n; i += std::max<size_t>(stride, 1)) {
    ToProto(report->samples[i], report->trace, i, m.interval, confidence,
            resp->add_samples());
  }
  for (const Verification& v : report->verifications)
    ToProto(v, resp->mutable_verifications());
  ToProto(req->camera_id(), report->extrinsics, resp->mutable_extrinsics());
  return grpc::Status::OK;
}

grpc::Status ModelService::DeleteModel(grpc::ServerContext* ctx,
                                       const v1::DeleteModelRequest* req,
                                       v1::DeleteModelResponse*) {
  GUARD(kTrain, req->camera_id());
  return ToGrpc(engine_.versions().Delete(req->camera_id(), req->version()));
}

grpc::Status ModelService::ActivateModel(grpc::ServerContext* ctx,
                                         const v1::ActivateModelRequest* req,
                                         v1::AliasState* resp) {
  GUARD(kActivate, req->camera_id());
  auto move = engine_.versions().Activate(req->camera_id(), req->version(), req->alias());
  if (!move.ok()) return ToGrpc(move.status());
  ToProto(*move, resp);
  return grpc::Status::OK;
}

grpc::Status ModelService::RollbackModel(grpc::ServerContext* ctx,
                                         const v1::RollbackModelRequest* req,
                                         v1::AliasState* resp) {
  GUARD(kActivate, req->camera_id());
  auto move = engine_.versions().Rollback(req->camera_id(), req->alias());
  if (!move.ok()) return ToGrpc(move.status());
  ToProto(*move, resp);
  return grpc::Status::OK;
}

grpc::Status ModelService::ImportModel(grpc::ServerContext* ctx,
                                       const v1::ImportModelRequest* req,
                                       v1::ModelVersion* resp) {
  GUARD(kTrain, req->camera_id());
  if (req->activate()) GUARD(kActivate, req->camera_id());
  if (const size_t bytes = req->model().ByteSizeLong(); bytes > wire::kMaxImportBytes) {
    return ToGrpc(InvalidArgument(
        "the version is " + std::to_string(bytes) + " bytes; accepted: at most " +
        std::to_string(wire::kMaxImportBytes) + " (a trained one is far smaller)"));
  }
  auto domain = FromProto(req->model());
  if (!domain.ok()) return ToGrpc(domain.status());
  auto model =
      engine_.Import(req->camera_id(), std::move(domain).value(), req->activate());
  if (!model.ok()) return ToGrpc(model.status());
  ToProto(**model, engine_.versions().Aliases(req->camera_id()), resp);
  return grpc::Status::OK;
}

namespace {

// Which events a WatchModels stream shows: those of the camera or cell it names, and
// only of cameras in the token's cells (`visible`, empty: every cell). Each camera is
// judged by its own cell, remembered from its earlier events, so that the deletion of a
// camera (whose cell the server then no longer holds) reaches only its cell's watchers.
class WatchFilter {
 public:
  WatchFilter(Engine& engine, const v1::WatchModelsRequest& req,
              std::vector<std::string> visible)
      : engine_(engine), req_(req), visible_(std::move(visible)) {}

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
    std::optional<std::string> cell = engine_.CellOfKnown(e.camera_id);
    // A camera never seen and gone now: its cell is unknown, and matches no cell.
    if (!cell) cell = e.kind == ModelEvent::kCameraDeleted ? "\n(unknown)" : "";
    return cells_.emplace(e.camera_id, *cell).first->second;
  }

  Engine& engine_;
  const v1::WatchModelsRequest& req_;
  const std::vector<std::string> visible_;
  std::map<std::string, std::string> cells_;
};

}  // namespace

grpc::Status ModelService::WatchModels(grpc::ServerContext* ctx,
                                       const v1::WatchModelsRequest* req,
                                       grpc::ServerWriter<v1::ModelEvent>* writer) {
  GUARD(kWatch, req->camera_id(), req->cell_id());
  if (req->camera_id().empty() && req->cell_id().empty() &&
      !gate_.VisibleCells(ctx).empty()) {
    return ToGrpc(
        Status(Code::kPermissionDenied,
               "this token is limited to some cells: name a camera or a cell to watch"));
  }
  // Subscribe before reading the current state, so that no move falls in between.
  auto sub = engine_.events().Subscribe();
  auto current = engine_.CurrentAliases(req->camera_id(), req->cell_id());
  if (!current.ok()) return ToGrpc(current.status());
  WatchFilter shown(engine_, *req, gate_.VisibleCells(ctx));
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

grpc::Status PredictionService::Answer(const grpc::ServerContextBase* ctx,
                                       const v1::PredictRequest& req,
                                       v1::Prediction* resp,
                                       ExtrinsicsHandle* extrinsics) const {
  if (Status s = gate_.Check(ctx, Permission::kPredict, req.camera_id()); !s.ok())
    return ToGrpc(s);
  Measurement m = FromProto(req.measurement());
  auto confidence = ConfidenceOf(req.confidence());
  if (!confidence.ok()) return ToGrpc(confidence.status());
  auto out = engine_.Predict(req.camera_id(), m, {req.version(), req.alias()},
                             req.allow_extrapolation(), *confidence);
  if (!out.ok()) return ToGrpc(out.status());
  if (Status s = RequireInterval(*out, req.confidence()); !s.ok()) return ToGrpc(s);
  ToProto(out->correction, out->version, m, resp);
  *extrinsics = out->extrinsics;
  return grpc::Status::OK;
}

grpc::ServerUnaryReactor* PredictionService::Predict(grpc::CallbackServerContext* ctx,
                                                     const v1::PredictRequest* req,
                                                     v1::Prediction* resp) {
  grpc::ServerUnaryReactor* reactor = ctx->DefaultReactor();
  if (req->has_filter() || req->reset_filter()) {
    // Silently answering unsmoothed would hide a client's mistake.
    reactor->Finish(grpc::Status(
        grpc::StatusCode::INVALID_ARGUMENT,
        "filter and reset_filter apply to PredictStream only: a unary Predict has no "
        "stream of measurements to smooth; send them over PredictStream, or drop the "
        "filter"));
    return reactor;
  }
  ExtrinsicsHandle extrinsics;
  grpc::Status s = Answer(ctx, *req, resp, &extrinsics);
  if (s.ok() && extrinsics) wire::AddRobotFrame(*extrinsics, resp);
  reactor->Finish(s);
  return reactor;
}

grpc::Status PredictionService::PredictBatch(grpc::ServerContext* ctx,
                                             const v1::PredictBatchRequest* req,
                                             v1::PredictBatchResponse* resp) {
  GUARD(kPredict, req->camera_id());
  if (req->measurements_size() > wire::kMaxBatchMeasurements) {
    return ToGrpc(
        InvalidArgument("the batch holds " + std::to_string(req->measurements_size()) +
                        " measurements; accepted: at most " +
                        std::to_string(wire::kMaxBatchMeasurements) +
                        " per PredictBatch (send more batches, or PredictStream)"));
  }
  // One pinned model answers the whole batch.
  auto confidence = ConfidenceOf(req->confidence());
  if (!confidence.ok()) return ToGrpc(confidence.status());
  auto model = engine_.ModelFor(req->camera_id(), {req->version(), req->alias()});
  if (!model.ok()) return ToGrpc(model.status());
  // And one snapshot of the extrinsics: every answer names the same.
  const ExtrinsicsHandle extrinsics = engine_.ExtrinsicsOf(req->camera_id());
  for (int i = 0; i < req->measurements_size(); ++i) {
    Measurement m = FromProto(req->measurements(i));
    auto c = engine_.CorrectWith(*model, extrinsics, m, req->allow_extrapolation(),
                                 *confidence);
    if (!c.ok()) {
      return ToGrpc(Status(c.status().code(), "measurement " + std::to_string(i) + ": " +
                                                  c.status().message()));
    }
    if (Status s = RequireInterval(*c, req->confidence()); !s.ok()) return ToGrpc(s);
    ToProto(*c, m, resp->add_predictions());
  }
  return grpc::Status::OK;
}

grpc::ServerBidiReactor<v1::PredictRequest, v1::Prediction>*
PredictionService::PredictStream(grpc::CallbackServerContext* ctx) {
  // The stream's reads, hence its answers, come one at a time: the filter needs no lock.
  auto filter = std::make_shared<StreamFilter>();
  return new AnswerEachReactor(
      [this, ctx, filter](const v1::PredictRequest& req, v1::Prediction* resp) {
        ExtrinsicsHandle extrinsics;
        grpc::Status s = Answer(ctx, req, resp, &extrinsics);
        if (!s.ok()) return s;
        if (Status f = filter->Apply(req, resp); !f.ok()) return ToGrpc(f);
        // Smoothed in the camera's frame: the robot's follows from the final answer.
        if (extrinsics) wire::AddRobotFrame(*extrinsics, resp);
        return grpc::Status::OK;
      });
}

namespace {

// A frame's detection and correction, with its interval at the request's confidence.
Result<FramePrediction> PredictFrameOf(Engine& engine, const v1::FramePredictRequest& req,
                                       double confidence,
                                       vision::MarkerTracker* tracker = nullptr) {
  LUXPOSE_ASSIGN_OR_RETURN(
      auto out, engine.PredictFrame(req.camera_id(), FromProto(req.frame()), req.lux(),
                                    {req.version(), req.alias()},
                                    req.allow_extrapolation(), confidence, tracker));
  for (const MarkerCorrection& m : out.markers) {
    if (Status s = RequireInterval(m.outcome, req.confidence()); !s.ok()) {
      return Status(s.code(), "marker " + std::to_string(m.pose.id) + ": " + s.message());
    }
  }
  return out;
}

// What must be refused before a frame is looked at: the caller's rights, the
// confidence, the filter's parameters.
Result<double> CheckFrameRequest(const Gate& gate, const grpc::ServerContextBase* ctx,
                                 const v1::FramePredictRequest& req) {
  LUXPOSE_RETURN_IF_ERROR(gate.Check(ctx, Permission::kPredict, req.camera_id()));
  if (req.has_filter()) LUXPOSE_RETURN_IF_ERROR(StreamFilter::Check(req.filter()));
  return ConfidenceOf(req.confidence());
}

}  // namespace

grpc::Status PredictionService::PredictFrame(grpc::ServerContext* ctx,
                                             const v1::FramePredictRequest* req,
                                             v1::FramePredictResponse* resp) {
  GUARD(kPredict, req->camera_id());
  if (req->has_filter()) {
    return ToGrpc(InvalidArgument(
        "filter applies to PredictFrameStream only: a single frame has nothing to "
        "smooth; send the frames over PredictFrameStream, or drop the filter"));
  }
  auto confidence = ConfidenceOf(req->confidence());
  if (!confidence.ok()) return ToGrpc(confidence.status());
  auto out = PredictFrameOf(engine_, *req, *confidence);
  if (!out.ok()) return ToGrpc(out.status());
  ToProto(*out, req->lux(), resp);
  return grpc::Status::OK;
}

grpc::Status PredictionService::PredictFrameStream(
    grpc::ServerContext* ctx,
    grpc::ServerReaderWriter<v1::FramePredictResponse, v1::FramePredictRequest>* stream) {
  // Each frame is detected on its own thread, searched first around the markers the
  // stream's last detected frame showed (vision::MarkerTracker); answers leave in
  // arrival order, through the stream's filters. The request lives in the task, so the
  // frame's bytes outlive the work on them.
  // A frame's answer, with the extrinsics its markers were mapped with (null: none).
  struct Answered {
    v1::FramePredictResponse resp;
    ExtrinsicsHandle extrinsics;
  };
  struct Pending {
    std::shared_ptr<v1::FramePredictRequest> req;
    std::future<Answered> answer;
  };
  // Declared before the tasks, so that it outlives every one of them.
  vision::MarkerTracker tracker;
  std::deque<Pending> pending;
  FrameStreamFilter filter;
  auto write_oldest = [&] {
    Answered a = pending.front().answer.get();
    v1::FramePredictResponse& resp = a.resp;
    filter.Apply(*pending.front().req, &resp);
    // Smoothed in the camera's frame: the robot's follows it, with the extrinsics the
    // answer was made with (never a second lookup).
    if (a.extrinsics) {
      for (auto& m : *resp.mutable_markers())
        if (m.prediction().filtered() && m.prediction().has_robot_x_mm())
          wire::AddRobotFrame(*a.extrinsics, m.mutable_prediction());
    }
    pending.pop_front();
    return stream->Write(resp);
  };
  int64_t sequence = 0;
  bool open = true;
  auto req = std::make_shared<v1::FramePredictRequest>();
  while (open && stream->Read(req.get())) {
    auto confidence = CheckFrameRequest(gate_, ctx, *req);
    if (!confidence.ok()) {
      // Answered in order, like any failing frame; the stream goes on.
      pending.push_back({req, std::async(std::launch::deferred,
                                         [s = confidence.status(), seq = sequence++] {
                                           Answered a;
                                           a.resp.set_sequence(seq);
                                           FrameStreamFilter::Fail(s, &a.resp);
                                           return a;
                                         })});
    } else {
      pending.push_back(
          {req, std::async(std::launch::async,
                           [this, req, c = *confidence, seq = sequence++, &tracker] {
                             Answered a;
                             auto out = PredictFrameOf(engine_, *req, c, &tracker);
                             if (out.ok()) {
                               ToProto(*out, req->lux(), &a.resp);
                               a.extrinsics = out->extrinsics;
                             } else {
                               FrameStreamFilter::Fail(out.status(), &a.resp);
                             }
                             a.resp.set_sequence(seq);
                             return a;
                           })});
    }
    req = std::make_shared<v1::FramePredictRequest>();
    while (open && static_cast<int>(pending.size()) >= frame_window_)
      open = write_oldest();
  }
  while (open && !pending.empty()) open = write_oldest();
  for (auto& p : pending) p.answer.wait();  // the client went away: finish, then drop
  if (ctx->IsCancelled()) return grpc::Status::CANCELLED;
  return grpc::Status::OK;
}

namespace {

void EchoOf(const v1::PredictRequest& req, v1::Prediction* resp) {
  const v1::Measurement& m = req.measurement();
  resp->set_x_mm(m.x_mm());
  resp->set_y_mm(m.y_mm());
  resp->set_z_mm(m.z_mm());
  *resp->mutable_measured() = m;
  resp->set_version(req.version());
}

}  // namespace

grpc::ServerUnaryReactor* DiagnosticsService::Echo(grpc::CallbackServerContext* ctx,
                                                   const v1::PredictRequest* req,
                                                   v1::Prediction* resp) {
  grpc::ServerUnaryReactor* reactor = ctx->DefaultReactor();
  if (Status s = gate_.CheckAuthenticated(ctx); !s.ok()) {
    reactor->Finish(ToGrpc(s));
    return reactor;
  }
  EchoOf(*req, resp);
  reactor->Finish(grpc::Status::OK);
  return reactor;
}

grpc::ServerBidiReactor<v1::PredictRequest, v1::Prediction>*
DiagnosticsService::EchoStream(grpc::CallbackServerContext* ctx) {
  Status gate = gate_.CheckAuthenticated(ctx);
  return new AnswerEachReactor(
      [gate](const v1::PredictRequest& req, v1::Prediction* resp) {
        if (!gate.ok()) return ToGrpc(gate);
        EchoOf(req, resp);
        return grpc::Status::OK;
      });
}

grpc::Status MonitoringService::Verify(grpc::ServerContext* ctx,
                                       const v1::VerifyRequest* req,
                                       v1::VerifyResponse* resp) {
  GUARD(kVerify, req->camera_id());
  auto confidence = ConfidenceOf(req->confidence());
  if (!confidence.ok()) return ToGrpc(confidence.status());
  auto out = engine_.Verify(FromProto(*req), req->allow_extrapolation(), *confidence);
  if (!out.ok()) return ToGrpc(out.status());
  ToProto(out->stored, out->corrections, resp);
  if (out->extrinsics) {
    for (v1::VerifyAnswer& a : *resp->mutable_answers())
      if (a.has_prediction())
        wire::AddRobotFrame(*out->extrinsics, a.mutable_prediction());
  }
  return grpc::Status::OK;
}

grpc::Status MonitoringService::Drift(grpc::ServerContext* ctx,
                                      const v1::DriftRequest* req,
                                      v1::DriftResponse* resp) {
  GUARD(kRead, req->camera_id());
  auto report = engine_.Drift(req->camera_id(), req->since_unix());
  if (!report.ok()) return ToGrpc(report.status());
  resp->set_camera_id(req->camera_id());
  for (const VersionDrift& d : report->versions) ToProto(d, resp->add_versions());
  resp->set_verifications(static_cast<int64_t>(report->verifications));
  return grpc::Status::OK;
}

grpc::Status MonitoringService::Compare(grpc::ServerContext* ctx,
                                        const v1::CompareRequest* req,
                                        v1::CompareResponse* resp) {
  GUARD(kRead, req->camera_id());
  const std::string& base = req->baseline_alias();
  const std::string& cand = req->alias();
  auto report = engine_.Compare(req->camera_id(), base.empty() ? "production" : base,
                                cand.empty() ? "shadow" : cand, req->since_unix());
  if (!report.ok()) return ToGrpc(report.status());
  resp->set_camera_id(req->camera_id());
  ToProto(report->paired, resp);
  resp->mutable_baseline()->set_alias(report->baseline_alias);
  resp->mutable_baseline()->set_nested_mae_mm(report->baseline_nested_mae_mm);
  resp->mutable_candidate()->set_alias(report->candidate_alias);
  resp->mutable_candidate()->set_nested_mae_mm(report->candidate_nested_mae_mm);
  return grpc::Status::OK;
}

grpc::Status MonitoringService::RunFromVerifications(
    grpc::ServerContext* ctx, const v1::RunFromVerificationsRequest* req,
    v1::UploadRunResponse* resp) {
  GUARD(kUpload, req->camera_id());
  auto out = engine_.RunFromVerifications(req->camera_id(), req->since_unix(),
                                          {req->note(), "", req->idempotency_key()});
  if (!out.ok()) return ToGrpc(out.status());
  ToProto(*out, resp);
  return grpc::Status::OK;
}

}  // namespace luxpose::server
