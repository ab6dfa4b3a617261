// Reading verifications from CSV: measurements whose true position is known.
//
// The header names the columns, in any order: measured_x_mm, measured_y_mm,
// measured_z_mm, lux and true_z_mm are required; true_x_mm, true_y_mm (empty cells:
// unknown), timestamp_us (microseconds since the Unix epoch; empty: when sent) and stop
// (ignored) are optional, so a calibration run's CSV reads as verifications too.
#pragma once

#include <string>
#include <vector>

#include "common/status.h"
#include "model/verification.h"

namespace luxpose {

// INVALID_ARGUMENT naming the line number and column of the first malformed cell.
Result<std::vector<Verification>> ParseVerificationCsv(const std::string& text);

// ParseVerificationCsv on a file's contents; NOT_FOUND when it cannot be read.
Result<std::vector<Verification>> ReadVerificationCsv(const std::string& path);

}  // namespace luxpose
