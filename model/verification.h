// Verifications: measurements taken after calibration whose true position is known (a
// robot touching a fixture, a marker at a surveyed pose, a board at a known distance),
// each answered by every live version of its camera; and what they reveal about each
// version: its live error against what its training promised.
//
// Pure data and arithmetic; no I/O. Safe from any thread.
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "common/status.h"
#include "model/model_version.h"
#include "model/sample.h"

namespace luxpose {

// What one live version answered to a verification.
struct VerifiedAnswer {
  std::string alias;
  int64_t version = 0;
  // False when the version refused (say, outside its trained span): `refusal` is why.
  bool answered = false;
  std::string refusal;
  double x_mm = 0, y_mm = 0, z_mm = 0;
  bool has_interval = false;
  double z_lo_mm = 0, z_hi_mm = 0;
  bool extrapolated = false;
  // The refusal's reason ("OUTSIDE_LUX_SPAN", model/refusal.h); not stored: empty on a
  // verification read back.
  std::string refusal_reason;
};

struct Verification {
  int64_t id = 0;  // set by the store
  std::string camera_id;
  Measurement measured;
  double true_z_mm = 0;
  std::optional<double> true_x_mm, true_y_mm;
  // When it was measured (the client's clock), and when the server received it.
  int64_t measured_at_us = 0;
  int64_t received_at_unix = 0;
  std::vector<VerifiedAnswer> answers;  // by alias
};

// measured_at_us must lie before the year 10000 (as Drift's since_unix).
inline constexpr int64_t kMaxMeasuredAtUs = 253'402'300'800LL * 1'000'000;

// INVALID_ARGUMENT unless the measurement is valid (ValidateMeasurement) and the truth
// obeys a calibration sample's limits (CheckSample: finite, within +-100,000 mm, true z
// above 0), and measured_at_us lies in [0, kMaxMeasuredAtUs).
Status CheckVerification(const Verification& v);

// One version's record over a camera's verifications.
struct VersionDrift {
  int64_t version = 0;
  std::string alias;  // of its latest answer
  size_t verifications = 0;
  size_t answered = 0;  // the rest it refused
  // Mean |corrected - true z| over its answers, and what its training promised (the
  // nested held-out MAE); their ratio (NaN without answers or promise).
  double live_mae_mm = 0;
  double nested_mae_mm = 0;
  double live_to_nested = 0;
  // The share of its answers with an interval whose interval held the true z (NaN when
  // none had one), over `with_interval` answers.
  double live_coverage = 0;
  size_t with_interval = 0;
  // The span of the verifications it answered or refused, and the span it was trained
  // on (zero when the version is gone).
  Span verified;
  Span trained;
  // Verifications outside the trained lux span.
  size_t outside_lux = 0;
  int64_t first_at_us = 0, last_at_us = 0;
};

// Per version that answered or refused any of `verifications`, in version order;
// `versions` gives each one's promise and trained span (a missing one keeps zeros).
std::vector<VersionDrift> DriftOf(const std::vector<Verification>& verifications,
                                  const std::map<int64_t, const ModelVersion*>& versions);

}  // namespace luxpose
