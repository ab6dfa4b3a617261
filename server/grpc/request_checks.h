// How every handler answers an error it meets before or after the domain.
#pragma once

#include "common/status.h"
#include "model/interval.h"  // ConfidenceOf, for the handlers
#include "server/grpc/status_map.h"

// Evaluates `expr`, a luxpose::Status (a Gate check, a validation); returns it from the
// enclosing handler as a grpc::Status when it is not OK.
#define LUXPOSE_GRPC_RETURN_IF_ERROR(expr)                          \
  do {                                                              \
    ::luxpose::Status _grpc_st = (expr);                            \
    if (!_grpc_st.ok()) return ::luxpose::server::ToGrpc(_grpc_st); \
  } while (0)
