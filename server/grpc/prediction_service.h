// PredictionService: corrected positions from measured poses and from frames, unary
// and streaming: the hot path.
#pragma once

#include "luxpose/v1/prediction.pb.h"
#include "luxpose/v1/prediction_service.grpc.pb.h"
#include "server/domain/extrinsics_manager.h"
#include "server/domain/predictor.h"
#include "server/domain/stream_smoother.h"
#include "server/grpc/gate.h"

namespace luxpose::server {

namespace v1 = ::luxpose::v1;

// Predict and PredictStream, the hot path, use the callback API (see docs/benchmarks.md,
// "Threading" for the measurements behind it); the rest are synchronous handlers.
class PredictionService final
    : public v1::PredictionService::WithCallbackMethod_Predict<
          v1::PredictionService::WithCallbackMethod_PredictStream<
              v1::PredictionService::Service>> {
 public:
  PredictionService(Predictor& predictor, ExtrinsicsManager& extrinsics, const Gate& gate,
                    int frame_window)
      : predictor_(predictor),
        extrinsics_(extrinsics),
        gate_(gate),
        frame_window_(frame_window) {}
  grpc::ServerUnaryReactor* Predict(grpc::CallbackServerContext* ctx,
                                    const v1::PredictRequest* req,
                                    v1::Prediction* resp) override;
  grpc::Status PredictBatch(grpc::ServerContext*, const v1::PredictBatchRequest* req,
                            v1::PredictBatchResponse* resp) override;
  // A failing request ends the stream with its status, unless the stream's first
  // request set continue_on_refusal: then it is answered in its place.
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
  // The answer to one request, for Predict and each message of PredictStream (then
  // smoothed by the stream's `smoother`; null for Predict), robot frame included.
  Status Answer(const grpc::ServerContextBase* ctx, const v1::PredictRequest& req,
                StreamSmoother* smoother, v1::Prediction* resp) const;

  Predictor& predictor_;
  ExtrinsicsManager& extrinsics_;
  const Gate& gate_;
  int frame_window_;
};

}  // namespace luxpose::server
