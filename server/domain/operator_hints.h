// Operator hints: what to do about a refusal or a warning, in the words of luxpose's
// own tools and fields.
//
// model/ says what is wrong and what is accepted, and names no tool; the domain adds
// the way out here, before the answer leaves it (Predictor, Monitor, the scale checks
// of uploads and training). Pure; safe from any thread.
#pragma once

#include <optional>

#include "common/status.h"
#include "model/camera.h"
#include "model/scale_check.h"

namespace luxpose::server {

// `s` with its way out appended: for a measurement outside what its range was tested
// on, "; luxposectl plan says which runs cover it; set allow_extrapolation to answer
// anyway". Any other status as it is.
Status WithOperatorHint(const Status& s);

// RegisteredScaleOf(camera), naming where the operator sets the marker side and the
// focal length.
std::optional<RegisteredScale> RegisteredScaleWithHints(const Camera& camera);

}  // namespace luxpose::server
