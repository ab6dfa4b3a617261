// The edge between luxpose::Status and grpc::Status: the codes are the same numbers.
#pragma once

#include <grpcpp/support/status.h>

#include "common/status.h"

namespace luxpose::server {

inline grpc::Status ToGrpc(const Status& s) {
  if (s.ok()) return grpc::Status::OK;
  return grpc::Status(static_cast<grpc::StatusCode>(s.code()), s.message());
}

}  // namespace luxpose::server
