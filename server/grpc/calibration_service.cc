#include "server/grpc/calibration_service.h"

#include <algorithm>
#include <chrono>
#include <optional>

#include "common/text.h"
#include "server/grpc/pages.h"
#include "server/grpc/request_checks.h"
#include "wire/answers.h"
#include "wire/camera.h"
#include "wire/extrinsics.h"
#include "wire/sample.h"
#include "wire/vision.h"

namespace luxpose::server {

using wire::FromProto;
using wire::ToProto;

grpc::Status CalibrationService::RegisterCamera(grpc::ServerContext* ctx,
                                                const v1::RegisterCameraRequest* req,
                                                v1::Camera* resp) {
  LUXPOSE_GRPC_RETURN_IF_ERROR(
      gate_.Check(ctx, Permission::kManageCameras, "",
                  req->camera().cell_id().empty() ? "(none)" : req->camera().cell_id()));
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
  auto view = cameras_.Register(std::move(c));
  if (!view.ok()) return ToGrpc(view.status());
  ToProto(*view, resp);
  return grpc::Status::OK;
}

grpc::Status CalibrationService::GetCamera(grpc::ServerContext* ctx,
                                           const v1::GetCameraRequest* req,
                                           v1::Camera* resp) {
  LUXPOSE_GRPC_RETURN_IF_ERROR(gate_.Check(ctx, Permission::kRead, req->camera_id()));
  auto view = cameras_.Get(req->camera_id());
  if (!view.ok()) return ToGrpc(view.status());
  ToProto(*view, resp);
  return grpc::Status::OK;
}

grpc::Status CalibrationService::ListCameras(grpc::ServerContext* ctx,
                                             const v1::ListCamerasRequest* req,
                                             v1::ListCamerasResponse* resp) {
  LUXPOSE_GRPC_RETURN_IF_ERROR(gate_.Check(ctx, Permission::kRead, "", req->cell_id()));
  auto page = ParseNamePage(req->page_size(), req->page_token());
  if (!page.ok()) return ToGrpc(page.status());
  auto views = cameras_.List(req->cell_id());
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
  LUXPOSE_GRPC_RETURN_IF_ERROR(
      gate_.Check(ctx, Permission::kManageCameras, req->camera_id()));
  auto d = cameras_.Delete(req->camera_id());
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

// How much of a sample's source the server quotes.
constexpr size_t kMaxSourceChars = 100;

// Adds a batch of an upload, measuring the stops sent as frames now, as they arrive:
// only their poses are kept, not their frames.
Status AddBatch(Predictor& predictor, const v1::RunHeader& header,
                const v1::SampleBatch& batch, RunUpload& upload) {
  for (const v1::Sample& p : batch.samples()) {
    Sample s = FromProto(p);
    std::string source = Printable(p.source(), kMaxSourceChars);
    std::optional<FieldError> problem;
    if (p.frames_size() > 0) {
      std::vector<vision::FrameView> frames;
      for (const v1::Frame& f : p.frames()) frames.push_back(FromProto(f));
      auto measured =
          predictor.MeasureStop(header.camera_id(), frames, DropFirst(header), s);
      if (!measured.ok()) {
        const Status& e = measured.status();
        return Status(e.code(),
                      SampleLabel(upload.rows() + 1, source) + ": " + e.message());
      }
      problem = *measured;
    }
    LUXPOSE_RETURN_IF_ERROR(upload.Add(std::move(s), problem, std::move(source)));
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
  LUXPOSE_GRPC_RETURN_IF_ERROR(gate_.Check(ctx, Permission::kUpload, header.camera_id()));
  auto prior = cameras_.PriorUpload(header.camera_id(), header.idempotency_key());
  if (!prior.ok()) return ToGrpc(prior.status());
  if (*prior) {
    ToProto(**prior, resp);
    return grpc::Status::OK;
  }
  auto upload = cameras_.BeginUpload(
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
    } else if (Status s = AddBatch(predictor_, header, msg.samples(), **upload);
               !s.ok()) {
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
  LUXPOSE_GRPC_RETURN_IF_ERROR(gate_.Check(ctx, Permission::kRead, req->camera_id()));
  auto page = ParsePage(req->page_size(), req->page_token());
  if (!page.ok()) return ToGrpc(page.status());
  auto runs = cameras_.ListRuns(req->camera_id());
  if (!runs.ok()) return ToGrpc(runs.status());
  resp->set_next_page_token(FillPage(
      *runs, *page, [](const Run& r) { return r.id; },
      [](const Run& r, v1::Run* p) { ToProto(r, p); }, resp->mutable_runs()));
  return grpc::Status::OK;
}

grpc::Status CalibrationService::DeleteRun(grpc::ServerContext* ctx,
                                           const v1::DeleteRunRequest* req,
                                           v1::DeleteRunResponse* resp) {
  LUXPOSE_GRPC_RETURN_IF_ERROR(gate_.Check(ctx, Permission::kUpload, req->camera_id()));
  auto n = cameras_.DeleteRun(req->camera_id(), req->run_id());
  if (!n.ok()) return ToGrpc(n.status());
  resp->set_samples_deleted(*n);
  return grpc::Status::OK;
}

grpc::Status CalibrationService::Detect(grpc::ServerContext* ctx,
                                        const v1::DetectRequest* req,
                                        v1::DetectResponse* resp) {
  LUXPOSE_GRPC_RETURN_IF_ERROR(gate_.Check(ctx, Permission::kRead, req->camera_id()));
  auto start = std::chrono::steady_clock::now();
  auto d = predictor_.Detect(req->camera_id(), FromProto(req->frame()));
  if (!d.ok()) return ToGrpc(d.status());
  ToProto(*d, resp);
  resp->set_detect_ms(
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
          .count());
  return grpc::Status::OK;
}

grpc::Status CalibrationService::SetExtrinsics(grpc::ServerContext* ctx,
                                               const v1::SetExtrinsicsRequest* req,
                                               v1::ExtrinsicsResponse* resp) {
  LUXPOSE_GRPC_RETURN_IF_ERROR(gate_.Check(ctx, Permission::kActivate, req->camera_id()));
  const std::string who = gate_.CallerName(ctx);
  Result<std::optional<Extrinsics>> out = InvalidArgument(
      "say how: pairs (point pairs to fit), transform (a rotation and translation) or "
      "clear");
  if (req->has_pairs()) {
    out = extrinsics_.FitFromPairs(req->camera_id(), FromProto(req->pairs()),
                                   req->with_scale(), who);
  } else if (req->has_transform()) {
    auto t = FromProto(req->transform());
    if (!t.ok()) return ToGrpc(t.status());
    out = extrinsics_.SetTransform(req->camera_id(), *t, who);
  } else if (req->has_clear()) {
    out = extrinsics_.SetTransform(req->camera_id(), std::nullopt, who);
  }
  if (!out.ok()) return ToGrpc(out.status());
  ToProto(req->camera_id(), *out, resp);
  return grpc::Status::OK;
}

grpc::Status CalibrationService::GetExtrinsics(grpc::ServerContext* ctx,
                                               const v1::ExtrinsicsRequest* req,
                                               v1::ExtrinsicsResponse* resp) {
  LUXPOSE_GRPC_RETURN_IF_ERROR(gate_.Check(ctx, Permission::kRead, req->camera_id()));
  auto e = extrinsics_.Current(req->camera_id());
  if (!e.ok()) return ToGrpc(e.status());
  ToProto(req->camera_id(), *e, resp);
  return grpc::Status::OK;
}

grpc::Status CalibrationService::ListExtrinsics(grpc::ServerContext* ctx,
                                                const v1::ExtrinsicsRequest* req,
                                                v1::ExtrinsicsHistory* resp) {
  LUXPOSE_GRPC_RETURN_IF_ERROR(gate_.Check(ctx, Permission::kRead, req->camera_id()));
  auto history = extrinsics_.History(req->camera_id());
  if (!history.ok()) return ToGrpc(history.status());
  ToProto(req->camera_id(), *history, resp);
  return grpc::Status::OK;
}

grpc::Status CalibrationService::RollbackExtrinsics(grpc::ServerContext* ctx,
                                                    const v1::ExtrinsicsRequest* req,
                                                    v1::ExtrinsicsResponse* resp) {
  LUXPOSE_GRPC_RETURN_IF_ERROR(gate_.Check(ctx, Permission::kActivate, req->camera_id()));
  auto e = extrinsics_.Rollback(req->camera_id());
  if (!e.ok()) return ToGrpc(e.status());
  ToProto(req->camera_id(), *e, resp);
  return grpc::Status::OK;
}

}  // namespace luxpose::server
