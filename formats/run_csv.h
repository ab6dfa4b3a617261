// Reading a calibration run from CSV.
//
// The header names the columns, in any order: true_x_mm, true_y_mm, true_z_mm,
// measured_x_mm, measured_y_mm, measured_z_mm and lux are required; stop is optional.
// Unknown columns are an error (a typo must not silently drop a column).
#pragma once

#include <string>
#include <vector>

#include "common/status.h"
#include "model/sample.h"

namespace luxpose {

// INVALID_ARGUMENT naming the line number and column of the first malformed cell.
Result<std::vector<Sample>> ParseRunCsv(const std::string& text);

// ParseRunCsv on a file's contents; NOT_FOUND when it cannot be read.
Result<std::vector<Sample>> ReadRunCsv(const std::string& path);

}  // namespace luxpose
