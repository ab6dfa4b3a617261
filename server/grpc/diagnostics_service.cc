#include "server/grpc/diagnostics_service.h"

#include "server/grpc/answer_each_reactor.h"
#include "server/grpc/request_checks.h"

namespace luxpose::server {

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

}  // namespace luxpose::server
