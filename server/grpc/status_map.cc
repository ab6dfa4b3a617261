#include "server/grpc/status_map.h"

#include "google/rpc/error_info.pb.h"
#include "google/rpc/status.pb.h"

namespace luxpose::server {

grpc::Status ToGrpc(const Status& s) {
  if (s.ok()) return grpc::Status::OK;
  google::rpc::ErrorInfo info;
  info.set_reason(s.reason());
  info.set_domain(kErrorDomain);
  if (const ErrorInfo* given = s.info()) {
    for (const auto& [key, value] : given->metadata)
      (*info.mutable_metadata())[key] = value;
  }
  google::rpc::Status details;
  details.set_code(static_cast<int>(s.code()));
  details.set_message(s.message());
  details.add_details()->PackFrom(info);
  return grpc::Status(static_cast<grpc::StatusCode>(s.code()), s.message(),
                      details.SerializeAsString());
}

}  // namespace luxpose::server
