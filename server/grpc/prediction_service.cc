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

Status PredictionService::Answer(const grpc::ServerContextBase* ctx,
                                 const v1::PredictRequest& req, v1::Prediction* resp,
                                 ExtrinsicsHandle* extrinsics) const {
  LUXPOSE_RETURN_IF_ERROR(gate_.Check(ctx, Permission::kPredict, req.camera_id()));
  Measurement m = FromProto(req.measurement());
  LUXPOSE_ASSIGN_OR_RETURN(
      auto out, predictor_.Predict(req.camera_id(), m, {req.version(), req.alias()},
                                   req.allow_extrapolation(), req.confidence()));
  ToProto(out.correction, out.version, m, resp);
  *extrinsics = out.extrinsics;
  return Status::Ok();
}

grpc::ServerUnaryReactor* PredictionService::Predict(grpc::CallbackServerContext* ctx,
                                                     const v1::PredictRequest* req,
                                                     v1::Prediction* resp) {
  grpc::ServerUnaryReactor* reactor = ctx->DefaultReactor();
  if (req->has_filter() || req->reset_filter() || req->continue_on_refusal()) {
    // Silently answering unsmoothed, or failing where the client expected an answer in
    // place, would hide a client's mistake.
    reactor->Finish(ToGrpc(InvalidArgument(
        "filter, reset_filter and continue_on_refusal apply to PredictStream only: a "
        "unary Predict has no stream of measurements; send them over PredictStream, or "
        "drop those fields",
        ErrorInfo{"STREAM_ONLY_FIELD", {}})));
    return reactor;
  }
  ExtrinsicsHandle extrinsics;
  Status s = Answer(ctx, *req, resp, &extrinsics);
  if (s.ok() && extrinsics) wire::AddRobotFrame(*extrinsics, resp);
  reactor->Finish(ToGrpc(s));
  return reactor;
}

grpc::Status PredictionService::PredictBatch(grpc::ServerContext* ctx,
                                             const v1::PredictBatchRequest* req,
                                             v1::PredictBatchResponse* resp) {
  LUXPOSE_GRPC_RETURN_IF_ERROR(gate_.Check(ctx, Permission::kPredict, req->camera_id()));
  if (req->measurements_size() > wire::kMaxBatchMeasurements) {
    return ToGrpc(InvalidArgument(
        "the batch holds " + std::to_string(req->measurements_size()) +
            " measurements; accepted: at most " +
            std::to_string(wire::kMaxBatchMeasurements) +
            " per PredictBatch (send more batches, or PredictStream)",
        ErrorInfo{"BATCH_TOO_LARGE",
                  {{"value", std::to_string(req->measurements_size())},
                   {"hi", std::to_string(wire::kMaxBatchMeasurements)}}}));
  }
  LUXPOSE_GRPC_RETURN_IF_ERROR(ConfidenceOf(req->confidence()).status());
  // One pinned model answers the whole batch.
  auto model = predictor_.ModelFor(req->camera_id(), {req->version(), req->alias()});
  if (!model.ok()) return ToGrpc(model.status());
  // And one snapshot of the extrinsics: every answer names the same.
  const ExtrinsicsHandle extrinsics = extrinsics_.Of(req->camera_id());
  std::vector<Measurement> measured;
  measured.reserve(req->measurements_size());
  for (const v1::Measurement& m : req->measurements()) measured.push_back(FromProto(m));
  auto answers =
      predictor_.CorrectAll(*model, extrinsics, measured, req->allow_extrapolation(),
                            req->confidence(), !req->continue_on_refusal());
  for (size_t i = 0; i < answers.size(); ++i) {
    const std::string index = std::to_string(i);
    if (!answers[i].ok() && !req->continue_on_refusal())
      return ToGrpc(
          answers[i].status().Prefixed("measurement " + index + ": ", "index", index));
    v1::Prediction* p = resp->add_predictions();
    if (answers[i].ok()) {
      ToProto(*answers[i], measured[i], p);
    } else {
      wire::FailedToProto(answers[i].status(), p);
    }
    p->set_sequence(static_cast<int64_t>(i));
  }
  return grpc::Status::OK;
}

grpc::ServerBidiReactor<v1::PredictRequest, v1::Prediction>*
PredictionService::PredictStream(grpc::CallbackServerContext* ctx) {
  // The stream's reads, hence its answers, come one at a time: its state needs no lock.
  struct Stream {
    StreamFilter filter;
    int64_t sequence = 0;
    bool continue_on_refusal = false;
  };
  auto stream = std::make_shared<Stream>();
  return new AnswerEachReactor(
      [this, ctx, stream](const v1::PredictRequest& req, v1::Prediction* resp) {
        const int64_t sequence = stream->sequence++;
        if (sequence == 0) stream->continue_on_refusal = req.continue_on_refusal();
        Status s = AnswerInStream(ctx, req, stream->filter, resp);
        if (!s.ok() && !stream->continue_on_refusal) return ToGrpc(s);
        if (!s.ok()) wire::FailedToProto(s, resp);
        resp->set_sequence(sequence);
        return grpc::Status::OK;
      });
}

Status PredictionService::AnswerInStream(const grpc::ServerContextBase* ctx,
                                         const v1::PredictRequest& req,
                                         StreamFilter& filter,
                                         v1::Prediction* resp) const {
  ExtrinsicsHandle extrinsics;
  LUXPOSE_RETURN_IF_ERROR(Answer(ctx, req, resp, &extrinsics));
  LUXPOSE_RETURN_IF_ERROR(filter.Apply(req, resp));
  // Smoothed in the camera's frame: the robot's follows from the final answer.
  if (extrinsics) wire::AddRobotFrame(*extrinsics, resp);
  return Status::Ok();
}

namespace {

// A frame's detection and correction, with its interval at the request's confidence.
Result<FramePrediction> PredictFrameOf(Predictor& predictor,
                                       const v1::FramePredictRequest& req,
                                       vision::MarkerTracker* tracker = nullptr) {
  return predictor.PredictFrame(req.camera_id(), FromProto(req.frame()), req.lux(),
                                {req.version(), req.alias()}, req.allow_extrapolation(),
                                req.confidence(), tracker);
}

// What must be refused before a frame is looked at: the caller's rights, the
// confidence, the filter's parameters.
Status CheckFrameRequest(const Gate& gate, const grpc::ServerContextBase* ctx,
                         const v1::FramePredictRequest& req) {
  LUXPOSE_RETURN_IF_ERROR(gate.Check(ctx, Permission::kPredict, req.camera_id()));
  if (req.has_filter()) LUXPOSE_RETURN_IF_ERROR(StreamFilter::Check(req.filter()));
  return ConfidenceOf(req.confidence()).status();
}

}  // namespace

grpc::Status PredictionService::PredictFrame(grpc::ServerContext* ctx,
                                             const v1::FramePredictRequest* req,
                                             v1::FramePredictResponse* resp) {
  LUXPOSE_GRPC_RETURN_IF_ERROR(gate_.Check(ctx, Permission::kPredict, req->camera_id()));
  if (req->has_filter()) {
    return ToGrpc(InvalidArgument(
        "filter applies to PredictFrameStream only: a single frame has nothing to "
        "smooth; send the frames over PredictFrameStream, or drop the filter",
        ErrorInfo{"STREAM_ONLY_FIELD", {}}));
  }
  auto out = PredictFrameOf(predictor_, *req);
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
    Status checked = CheckFrameRequest(gate_, ctx, *req);
    if (!checked.ok()) {
      // Answered in order, like any failing frame; the stream goes on.
      pending.push_back(
          {req, std::async(std::launch::deferred, [s = checked, seq = sequence++] {
             Answered a;
             a.resp.set_sequence(seq);
             FrameStreamFilter::Fail(s, &a.resp);
             return a;
           })});
    } else {
      pending.push_back(
          {req, std::async(std::launch::async, [this, req, seq = sequence++, &tracker] {
             Answered a;
             auto out = PredictFrameOf(predictor_, *req, &tracker);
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
