#include "wire/enums.h"

namespace luxpose::wire {

v1::TrainingMethod TrainingMethodOf(Method m) {
  switch (m) {
    case Method::kSimple:
      return v1::TRAINING_METHOD_SIMPLE;
    case Method::kFixed:
      return v1::TRAINING_METHOD_FIXED;
    case Method::kFixedFallback:
      return v1::TRAINING_METHOD_FIXED_FALLBACK;
    case Method::kFixedShrunk:
      return v1::TRAINING_METHOD_FIXED_SHRUNK;
    case Method::kAuto:
      return v1::TRAINING_METHOD_AUTO;
  }
  return v1::TRAINING_METHOD_UNSPECIFIED;
}

v1::IntervalScaleKind IntervalScaleKindOf(ScaleKind k) {
  switch (k) {
    case ScaleKind::kConstant:
      return v1::INTERVAL_SCALE_KIND_CONSTANT;
    case ScaleKind::kDepth:
      return v1::INTERVAL_SCALE_KIND_Z;
    case ScaleKind::kDepthSquared:
      return v1::INTERVAL_SCALE_KIND_Z2;
    case ScaleKind::kLux:
      return v1::INTERVAL_SCALE_KIND_LUX;
  }
  return v1::INTERVAL_SCALE_KIND_UNSPECIFIED;
}

v1::ExtrinsicsSource ExtrinsicsSourceOf(const std::string& source) {
  if (source == "pairs") return v1::EXTRINSICS_SOURCE_PAIRS;
  if (source == "matrix") return v1::EXTRINSICS_SOURCE_MATRIX;
  return v1::EXTRINSICS_SOURCE_UNSPECIFIED;
}

v1::HoldoutScheme HoldoutSchemeOf(const std::string& scheme) {
  if (scheme == "leave-one-stop-out") return v1::HOLDOUT_SCHEME_LEAVE_ONE_STOP_OUT;
  if (scheme == "k-fold by stop") return v1::HOLDOUT_SCHEME_K_FOLD_BY_STOP;
  return v1::HOLDOUT_SCHEME_UNSPECIFIED;
}

std::optional<Method> MethodFrom(v1::TrainingMethod m) {
  for (Method known : {Method::kSimple, Method::kFixed, Method::kFixedFallback,
                       Method::kFixedShrunk, Method::kAuto}) {
    if (m != v1::TRAINING_METHOD_UNSPECIFIED && TrainingMethodOf(known) == m) return known;
  }
  return std::nullopt;
}

std::optional<ScaleKind> ScaleKindFrom(v1::IntervalScaleKind k) {
  for (ScaleKind known : kScaleKinds) {
    if (k != v1::INTERVAL_SCALE_KIND_UNSPECIFIED && IntervalScaleKindOf(known) == k) return known;
  }
  return std::nullopt;
}

}  // namespace luxpose::wire
