// Checks of a model version wherever it comes from: trained here, imported from another
// server, or read back from the store. Every number it holds is finite (where infinity
// has no meaning), every list and text is bounded, and its ranges match its light
// ranges. A version that fails them never serves: an import is refused, a trained one is
// not stored, and a stored one is quarantined.
//
// For the server's engine, the store and tests. Pure; safe to call from any thread.
#pragma once

#include <cstddef>

#include "common/status.h"
#include "model/model_version.h"

namespace luxpose {

// What a version may hold (docs/api.md#limits). A trained version stays far inside them:
// a few dozen candidates, at most one method summary per method, IntervalCalibration's
// kMaxStored residuals per interval.
struct VersionLimits {
  static constexpr size_t kMaxCandidates = 256;
  static constexpr size_t kMaxMethods = 16;
  static constexpr size_t kMaxRunIds = 10'000;
  static constexpr size_t kMaxFeatureSupport = kFeatureCount;
  static constexpr size_t kMaxBoundaries = LightRanges::kMaxBoundaries;
  static constexpr size_t kMaxWarnings = 8;
  // server_build, notes, warnings, skipped and not-compared reasons, coverage group labels.
  static constexpr size_t kMaxTextBytes = 512;
  // The trained span of a fit: lux and mm, like a measurement's own limits.
  static constexpr double kMaxAbsValue = 1e9;
};

// INVALID_ARGUMENT naming the first field that fails (its path, never its value when it
// is long): one range model per light range and at least one fitted, every fit's seven
// coefficients, spans and figures finite with a span whose min is not above its max,
// every figure and interval finite, counts and texts within VersionLimits, an interval
// with residuals that are not all zero, and an origin whose camera id is an id.
Status CheckVersion(const ModelVersion& m);

// The checks of an import: CheckVersion.
inline Status ValidateImported(const ModelVersion& m) { return CheckVersion(m); }

}  // namespace luxpose
