// A camera as the method sees it: its identity, its cell, and how its samples are split
// into light ranges for training.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "common/status.h"

namespace luxpose {

// Pinhole intrinsics with OpenCV's 5-term distortion (k1, k2, p1, p2, k3), in pixels.
struct Intrinsics {
  double fx = 0, fy = 0, cx = 0, cy = 0;
  double k1 = 0, k2 = 0, p1 = 0, p2 = 0, k3 = 0;
  int width = 0, height = 0;
};

// The fiducial a camera tracks.
struct MarkerSpec {
  // A name from OpenCV's predefined list: DICT_6X6_250, DICT_4X4_50,
  // DICT_APRILTAG_36h11...
  std::string dictionary = "DICT_6X6_250";
  // The marker ids to track; empty: any marker of the dictionary.
  std::vector<int> ids;
  double side_mm = 40;
};

// What a camera needs for luxpose to find the marker in its frames itself.
struct VisionConfig {
  Intrinsics intrinsics;
  MarkerSpec marker;
};

struct Camera {
  std::string id;
  std::string cell_id;
  std::string description;
  // Interior light-range boundaries in lux (see LightRanges).
  std::vector<double> boundaries_lux = {100, 200};
  uint32_t min_samples_per_range = 8;
  int64_t created_at_unix = 0;
  // Set for cameras that send frames; raw-pose cameras have none.
  std::optional<VisionConfig> vision;
};

inline constexpr uint32_t kDefaultMinSamplesPerRange = 8;
inline constexpr uint32_t kMaxMinSamplesPerRange = 100'000;
inline constexpr size_t kMaxIdLength = 64;
// Free text a client stores: a camera's description, a run's note and source file.
inline constexpr size_t kMaxTextBytes = 1024;

// INVALID_ARGUMENT when `value` is longer than kMaxTextBytes; `what` names the field.
Status CheckTextLength(const std::string& what, const std::string& value);

// INVALID_ARGUMENT unless `value` matches [A-Za-z0-9._-]{1,64}; `what` names the field.
Status ValidateId(const std::string& what, const std::string& value);

// Checks the numbers of a vision config: positive focal lengths, principal point inside
// the image, finite distortion, positive image size and marker side, ids >= 0. The
// dictionary name is checked by the vision module, which knows OpenCV's list.
Status ValidateVisionConfig(const VisionConfig& vision);

// Checks id, cell id, boundaries, minimum samples and vision config of a camera.
Status ValidateCamera(const Camera& camera);

}  // namespace luxpose
