#include "server/grpc/prediction_service.h"

#include <deque>
#include <future>
#include <memory>

#include "server/grpc/answer_each_reactor.h"
#include "server/grpc/request_checks.h"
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
                                 const v1::PredictRequest& req, StreamSmoother* smoother,
                                 v1::Prediction* resp) const {
  LUXPOSE_RETURN_IF_ERROR(gate_.Check(ctx, Permission::kPredict, req.camera_id()));
  Measurement m = FromProto(req.measurement());
  LUXPOSE_ASSIGN_OR_RETURN(
      auto out, predictor_.Predict(req.camera_id(), m, {req.version(), req.alias()},
                                   req.allow_extrapolation(), req.confidence()));
  if (smoother) {
    const OneEuroSettings params = wire::FromProto(req.filter());
    LUXPOSE_RETURN_IF_ERROR(smoother->Apply(req.has_filter() ? &params : nullptr,
                                            req.timestamp_us(), req.reset_filter(), out));
  }
  ToProto(out, m, resp);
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
  reactor->Finish(ToGrpc(Answer(ctx, *req, nullptr, resp)));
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
    StreamSmoother smoother;
    int64_t sequence = 0;
    bool continue_on_refusal = false;
  };
  auto stream = std::make_shared<Stream>();
  return new AnswerEachReactor(
      [this, ctx, stream](const v1::PredictRequest& req, v1::Prediction* resp) {
        const int64_t sequence = stream->sequence++;
        if (sequence == 0) stream->continue_on_refusal = req.continue_on_refusal();
        Status s = Answer(ctx, req, &stream->smoother, resp);
        if (!s.ok() && !stream->continue_on_refusal) return ToGrpc(s);
        if (!s.ok()) wire::FailedToProto(s, resp);
        resp->set_sequence(sequence);
        return grpc::Status::OK;
      });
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
  if (req.has_filter())
    LUXPOSE_RETURN_IF_ERROR(StreamSmoother::Check(wire::FromProto(req.filter())));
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
  // arrival order, through the stream's smoother. The request lives in the task, so the
  // frame's bytes outlive the work on them.
  struct Pending {
    std::shared_ptr<v1::FramePredictRequest> req;
    int64_t sequence;
    std::future<Result<FramePrediction>> answer;
  };
  // Declared before the tasks, so that it outlives every one of them.
  vision::MarkerTracker tracker;
  std::deque<Pending> pending;
  FrameSmoother smoother;
  auto write_oldest = [&] {
    Pending& p = pending.front();
    Result<FramePrediction> out = p.answer.get();
    if (out.ok()) {
      const OneEuroSettings params = wire::FromProto(p.req->filter());
      Status s = smoother.Apply(p.req->has_filter() ? &params : nullptr,
                                p.req->timestamp_us(), *out);
      if (!s.ok()) out = s;
    }
    v1::FramePredictResponse resp;
    if (out.ok()) {
      ToProto(*out, p.req->lux(), &resp);
    } else {
      wire::FailedToProto(out.status(), &resp);
    }
    resp.set_sequence(p.sequence);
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
      pending.push_back({req, sequence++, std::async(std::launch::deferred, [checked] {
                           return Result<FramePrediction>(checked);
                         })});
    } else {
      pending.push_back(
          {req, sequence++, std::async(std::launch::async, [this, req, &tracker] {
             return PredictFrameOf(predictor_, *req, &tracker);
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
