// Refusal: why a measurement gets no corrected position, as a value.
//
// Made where the decision is taken (Correct, the model choice, the interval check); the
// message, the metric label and the wire's ErrorInfo are all read from it, in
// refusal.cc only. Plain value; safe from any thread.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "common/status.h"
#include "model/sample.h"

namespace luxpose {

// The closed set of reasons (docs/api.md). Each has one gRPC code.
enum class Reason {
  kInvalidMeasurement,  // INVALID_ARGUMENT: a value no camera measures
  kOutsideLuxSpan,      // OUT_OF_RANGE: the light its range was tested on
  kOutsideDepthSpan,    // OUT_OF_RANGE: the measured z its range was tested on
  kOutsideImageSpan,    // OUT_OF_RANGE: where in the image (x/z, y/z) the runs saw it
  kOutsideLateralSpan,  // OUT_OF_RANGE: x or y in mm (versions from before image spans)
  kNonFinite,           // OUT_OF_RANGE: the version's answer is not a finite number
  kSkippedRange,        // FAILED_PRECONDITION: the lux falls into a range not fitted
  kVersionQuarantined,  // FAILED_PRECONDITION: the version serves nothing
  kNoInterval,          // FAILED_PRECONDITION: the interval asked for cannot be given
  kNoModel,             // FAILED_PRECONDITION: the camera has no trained model
};

struct Refusal {
  Reason reason = Reason::kInvalidMeasurement;
  // What was outside: "lux", "z", "x/z", "y/z", "x", "y"; the answer's field for
  // kNonFinite, "confidence" for kNoInterval, the measurement's field for
  // kInvalidMeasurement; empty where none applies.
  std::string axis;
  std::optional<double> value;
  // What is accepted on `axis` (margins included).
  std::optional<double> lo, hi;
  int64_t version = 0;       // 0: no version involved
  std::optional<int> range;  // the light range, 0-based
  std::string range_name;    // "1 [97, 186.5) lux"
  std::optional<Measurement> measured;
  std::string camera_id;  // kNoModel
  // Everything the range answers ("lux 98..185, measured z 546.97..830.61 mm, ..."),
  // for the outside reasons.
  std::string accepted;
  // What the message adds: the skipped range's or the quarantine's reason, why a
  // measurement is invalid; for kNoInterval the residuals needed.
  std::string detail;
};

// "OUTSIDE_LUX_SPAN"
const char* ReasonName(Reason r);
// The metric label: the name in lower case ("outside_lux_span").
std::string ReasonLabel(const std::string& reason_name);
Code CodeOf(Reason r);

// The reason of `s` when it is a refusal (its reason one of the set above), else none.
std::optional<Reason> ReasonOf(const Status& s);
// Whether `s` is a refusal.
bool IsRefusal(const Status& s);
// Whether `r` refuses a measurement outside what its range was tested on (the four
// OUTSIDE_* reasons), which allow_extrapolation answers anyway.
bool IsOutside(Reason r);

// The error a client receives: its code, its message (bounded) and ErrorInfo with the
// reason and metadata axis, value, lo, hi, version, range where they apply.
Status ToStatus(const Refusal& r);

// A number as metadata: the shortest text that reads back exactly ("0.1", "1e+300").
std::string MetadataNumber(double v);

}  // namespace luxpose
