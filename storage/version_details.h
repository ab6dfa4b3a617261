// The details column of a stored model version: what the version chose and how sure it
// is (method, features, candidates, x and y corrections, the z features beyond the
// published four, interval calibration) as one JSON document.
//
// Pure functions; safe to call from any thread.
#pragma once

#include <string>

#include "common/status.h"
#include "model/model_version.h"

namespace luxpose::storage {

// The document of `model`'s details.
std::string EncodeDetails(const ModelVersion& model);
// Applies a stored document to `model`, whose ranges are already read. INTERNAL when
// the document is malformed.
Status DecodeDetails(const std::string& text, ModelVersion& model);

}  // namespace luxpose::storage
