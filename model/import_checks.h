// Checks of a model version trained elsewhere before it is imported: its ranges match
// its light ranges, and every fit it serves is finite with a non-empty span.
//
// For the server's engine and tests. Pure; safe to call from any thread.
#pragma once

#include "common/status.h"
#include "model/model_version.h"

namespace luxpose {

// INVALID_ARGUMENT, naming what is wrong, when `m` has not one range model per light
// range, no fitted range, or a fitted range or simple model whose coefficients
// (intercept, x, y, z, lux) or span are not finite, or whose span is empty.
Status ValidateImported(const ModelVersion& m);

}  // namespace luxpose
