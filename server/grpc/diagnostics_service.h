// DiagnosticsService: the no-op baseline a client measures luxpose against.
#pragma once

#include "luxpose/v1/diagnostics_service.grpc.pb.h"
#include "luxpose/v1/prediction.pb.h"
#include "server/grpc/gate.h"

namespace luxpose::server {

namespace v1 = ::luxpose::v1;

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
