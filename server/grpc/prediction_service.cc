#include "server/grpc/prediction_service.h"

#include <deque>
#include <future>
#include <memory>

#include "server/grpc/answer_each_reactor.h"
#include "server/grpc/frame_stream_filter.h"
#include "server/grpc/request_checks.h"
#include "server/grpc/stream_filter.h"
#include "wire/answers.h"
#include "wire/extrinsics.h"
#include "wire/limits.h"
#include "wire/prediction.h"
#include "wire/sample.h"
#include "wire/vision.h"

namespace luxpose::server {

using wire::FromProto;
using wire::ToProto;

grpc::Status PredictionService::Answer(const grpc::ServerContextBase* ctx,
                                       const v1::PredictRequest& req,
                                       v1::Prediction* resp,
                                       ExtrinsicsHandle* extrinsics) const {
  LUXPOSE_GRPC_RETURN_IF_ERROR(gate_.Check(ctx, Permission::kPredict, req.camera_id()));
  Measurement m = FromProto(req.measurement());
  auto confidence = ConfidenceOf(req.confidence());
  if (!confidence.ok()) return ToGrpc(confidence.status());
  auto out = predictor_.Predict(req.camera_id(), m, {req.version(), req.alias()},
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
  LUXPOSE_GRPC_RETURN_IF_ERROR(gate_.Check(ctx, Permission::kPredict, req->camera_id()));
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
  auto model = predictor_.ModelFor(req->camera_id(), {req->version(), req->alias()});
  if (!model.ok()) return ToGrpc(model.status());
  // And one snapshot of the extrinsics: every answer names the same.
  const ExtrinsicsHandle extrinsics = extrinsics_.Of(req->camera_id());
  for (int i = 0; i < req->measurements_size(); ++i) {
    Measurement m = FromProto(req->measurements(i));
    auto c = predictor_.CorrectWith(*model, extrinsics, m, req->allow_extrapolation(),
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
Result<FramePrediction> PredictFrameOf(Predictor& predictor,
                                       const v1::FramePredictRequest& req,
                                       double confidence,
                                       vision::MarkerTracker* tracker = nullptr) {
  LUXPOSE_ASSIGN_OR_RETURN(
      auto out, predictor.PredictFrame(req.camera_id(), FromProto(req.frame()), req.lux(),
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
  LUXPOSE_GRPC_RETURN_IF_ERROR(gate_.Check(ctx, Permission::kPredict, req->camera_id()));
  if (req->has_filter()) {
    return ToGrpc(InvalidArgument(
        "filter applies to PredictFrameStream only: a single frame has nothing to "
        "smooth; send the frames over PredictFrameStream, or drop the filter"));
  }
  auto confidence = ConfidenceOf(req->confidence());
  if (!confidence.ok()) return ToGrpc(confidence.status());
  auto out = PredictFrameOf(predictor_, *req, *confidence);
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
                             auto out = PredictFrameOf(predictor_, *req, c, &tracker);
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

}  // namespace luxpose::server
