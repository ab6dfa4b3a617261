// A camera as the method sees it: its identity, its cell, and how its samples are split
// into light ranges for training.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "common/status.h"

namespace luxpose {

struct Camera {
  std::string id;
  std::string cell_id;
  std::string description;
  // Interior light-range boundaries in lux (see LightRanges).
  std::vector<double> boundaries_lux = {100, 200};
  uint32_t min_samples_per_range = 8;
  int64_t created_at_unix = 0;
};

inline constexpr uint32_t kDefaultMinSamplesPerRange = 8;
inline constexpr size_t kMaxIdLength = 64;

// INVALID_ARGUMENT unless `value` matches [A-Za-z0-9._-]{1,64}; `what` names the field.
Status ValidateId(const std::string& what, const std::string& value);

// Checks id, cell id, boundaries and minimum samples of a camera to register.
Status ValidateCamera(const Camera& camera);

}  // namespace luxpose
