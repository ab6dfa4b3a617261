// What every handler checks before it calls the domain, and how it answers an error:
// the caller's rights (the Gate), the confidence asked for, an interval that was asked
// for and cannot be given.
#pragma once

#include "answers/answers.h"
#include "common/status.h"
#include "server/grpc/status_map.h"

// Evaluates `expr`, a luxpose::Status (a Gate check, a validation); returns it from the
// enclosing handler as a grpc::Status when it is not OK.
#define LUXPOSE_GRPC_RETURN_IF_ERROR(expr)                          \
  do {                                                              \
    ::luxpose::Status _grpc_st = (expr);                            \
    if (!_grpc_st.ok()) return ::luxpose::server::ToGrpc(_grpc_st); \
  } while (0)

namespace luxpose::server {

// A request's confidence: 0 is the default; anything else must lie in (0, 1).
Result<double> ConfidenceOf(double requested);

// An interval asked for explicitly that the version cannot give is an error; the
// default one is simply left out.
Status RequireInterval(const PredictOutcome& out, double requested);

}  // namespace luxpose::server
