// The edge between luxpose::Status and grpc::Status: the codes are the same numbers.
// Every error carries a google.rpc.Status in its details (grpc-status-details-bin) with
// one google.rpc.ErrorInfo: the Status's reason (its code's name when it names none),
// domain "luxpose.v1", and its metadata. Built only for errors: an OK answer costs
// nothing more.
#pragma once

#include <grpcpp/support/status.h>

#include "common/status.h"

namespace luxpose::server {

inline constexpr char kErrorDomain[] = "luxpose.v1";

grpc::Status ToGrpc(const Status& s);

}  // namespace luxpose::server
