// MonitoringService: live verification, drift, comparisons, runs from verifications.
#pragma once

#include "luxpose/v1/monitoring.pb.h"
#include "luxpose/v1/monitoring_service.grpc.pb.h"
#include "luxpose/v1/run.pb.h"
#include "server/domain/monitor.h"
#include "server/grpc/gate.h"

namespace luxpose::server {

namespace v1 = ::luxpose::v1;

// Live verification: measurements of known truth answered by every live version and
// stored, and the drift of each version they reveal.
class MonitoringService final : public v1::MonitoringService::Service {
 public:
  MonitoringService(Monitor& monitor, const Gate& gate)
      : monitor_(monitor), gate_(gate) {}
  grpc::Status Verify(grpc::ServerContext* ctx, const v1::VerifyRequest* req,
                      v1::VerifyResponse* resp) override;
  grpc::Status Drift(grpc::ServerContext* ctx, const v1::DriftRequest* req,
                     v1::DriftResponse* resp) override;
  grpc::Status Compare(grpc::ServerContext* ctx, const v1::CompareRequest* req,
                       v1::CompareResponse* resp) override;
  grpc::Status RunFromVerifications(grpc::ServerContext* ctx,
                                    const v1::RunFromVerificationsRequest* req,
                                    v1::UploadRunResponse* resp) override;

 private:
  Monitor& monitor_;
  const Gate& gate_;
};

}  // namespace luxpose::server
