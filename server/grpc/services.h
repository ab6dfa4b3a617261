// The five gRPC services, one file each: every handler checks the caller (the Gate),
// translates the request through wire/, calls its part of the domain, and maps the
// answer back through wire/. No logic of the method lives here.
#pragma once

#include "server/grpc/calibration_service.h"
#include "server/grpc/diagnostics_service.h"
#include "server/grpc/model_service.h"
#include "server/grpc/monitoring_service.h"
#include "server/grpc/prediction_service.h"
