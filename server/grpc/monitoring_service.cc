#include "server/grpc/monitoring_service.h"

#include "server/grpc/request_checks.h"
#include "wire/answers.h"
#include "wire/verification.h"

namespace luxpose::server {

using wire::FromProto;
using wire::ToProto;

grpc::Status MonitoringService::Verify(grpc::ServerContext* ctx,
                                       const v1::VerifyRequest* req,
                                       v1::VerifyResponse* resp) {
  LUXPOSE_GRPC_RETURN_IF_ERROR(gate_.Check(ctx, Permission::kVerify, req->camera_id()));
  auto confidence = ConfidenceOf(req->confidence());
  if (!confidence.ok()) return ToGrpc(confidence.status());
  auto out = monitor_.Verify(FromProto(*req), req->allow_extrapolation(), *confidence);
  if (!out.ok()) return ToGrpc(out.status());
  ToProto(*out, resp);
  return grpc::Status::OK;
}

grpc::Status MonitoringService::Drift(grpc::ServerContext* ctx,
                                      const v1::DriftRequest* req,
                                      v1::DriftResponse* resp) {
  LUXPOSE_GRPC_RETURN_IF_ERROR(gate_.Check(ctx, Permission::kRead, req->camera_id()));
  auto report = monitor_.Drift(req->camera_id(), req->since_unix());
  if (!report.ok()) return ToGrpc(report.status());
  ToProto(req->camera_id(), *report, resp);
  return grpc::Status::OK;
}

grpc::Status MonitoringService::Compare(grpc::ServerContext* ctx,
                                        const v1::CompareRequest* req,
                                        v1::CompareResponse* resp) {
  LUXPOSE_GRPC_RETURN_IF_ERROR(gate_.Check(ctx, Permission::kRead, req->camera_id()));
  const std::string& base = req->baseline_alias();
  const std::string& cand = req->alias();
  auto report = monitor_.Compare(req->camera_id(), base.empty() ? "production" : base,
                                 cand.empty() ? "shadow" : cand, req->since_unix());
  if (!report.ok()) return ToGrpc(report.status());
  ToProto(req->camera_id(), *report, resp);
  return grpc::Status::OK;
}

grpc::Status MonitoringService::RunFromVerifications(
    grpc::ServerContext* ctx, const v1::RunFromVerificationsRequest* req,
    v1::UploadRunResponse* resp) {
  LUXPOSE_GRPC_RETURN_IF_ERROR(gate_.Check(ctx, Permission::kUpload, req->camera_id()));
  auto out = monitor_.RunFromVerifications(req->camera_id(), req->since_unix(),
                                           {req->note(), "", req->idempotency_key()});
  if (!out.ok()) return ToGrpc(out.status());
  ToProto(*out, resp);
  return grpc::Status::OK;
}

}  // namespace luxpose::server
