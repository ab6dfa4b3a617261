// The closed sets the contract carries both as a string (first) and as an enum (beside
// it): training method, interval scale kind, extrinsics source, holdout scheme. Each
// to its enum, and the two a request may give back to the domain. Pure functions.
#pragma once

#include <optional>
#include <string>

#include "luxpose/v1/extrinsics.pb.h"
#include "luxpose/v1/model_version.pb.h"
#include "model/interval_scale.h"
#include "model/model_version.h"

namespace luxpose::wire {

namespace v1 = ::luxpose::v1;

v1::TrainingMethod TrainingMethodOf(Method m);
v1::IntervalScaleKind IntervalScaleKindOf(ScaleKind k);
// "pairs" or "matrix"; anything else UNSPECIFIED.
v1::ExtrinsicsSource ExtrinsicsSourceOf(const std::string& source);
// "leave-one-stop-out" or "k-fold by stop"; anything else UNSPECIFIED.
v1::HoldoutScheme HoldoutSchemeOf(const std::string& scheme);

// None for UNSPECIFIED or a value this build does not know.
std::optional<Method> MethodFrom(v1::TrainingMethod m);
std::optional<ScaleKind> ScaleKindFrom(v1::IntervalScaleKind k);

}  // namespace luxpose::wire
