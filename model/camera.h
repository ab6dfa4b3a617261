// A camera as the method sees it: its identity, its cell, and how its samples are split
// into light ranges for training.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "common/status.h"

namespace luxpose {

// How a lens bends rays: OpenCV's radial-tangential model (calib3d; ROS's plumb_bob
// and rational_polynomial), or its fisheye model (cv::fisheye; ROS's equidistant).
enum class DistortionModel { kRadialTangential, kFisheye };

// Pinhole intrinsics in pixels and the lens distortion, in OpenCV's order:
//   radial-tangential: k1 k2 p1 p2 [k3 [k4 k5 k6 [s1 s2 s3 s4 [tx ty]]]]
//                      (4, 5, 8, 12 or 14 terms; none: no distortion)
//   fisheye:           k1 k2 k3 k4 (exactly 4)
// width and height are the image size the camera matrix holds for; 0 x 0 when the
// calibration file left it out (the camera's first frame then fixes it).
struct Intrinsics {
  double fx = 0, fy = 0, cx = 0, cy = 0;
  std::vector<double> distortion;
  int width = 0, height = 0;
  DistortionModel model = DistortionModel::kRadialTangential;

  bool HasImageSize() const { return width > 0 && height > 0; }
  // The coefficient `i` in OpenCV's order, 0 past the end.
  double Coefficient(size_t i) const { return i < distortion.size() ? distortion[i] : 0; }
};

// The distortion term counts OpenCV accepts for `model`, e.g. "4, 5, 8, 12 or 14".
const char* AcceptedDistortionTerms(DistortionModel model);
bool IsAcceptedDistortionTerms(DistortionModel model, size_t terms);
// "radial_tangential" or "fisheye", as storage, JSON and the CLI name them; Parse also
// takes ROS's plumb_bob, rational_polynomial and equidistant, nullopt for others.
const char* DistortionModelName(DistortionModel model);
std::optional<DistortionModel> ParseDistortionModel(const std::string& name);

// The intrinsics of the same camera delivering frames of width x height: the camera
// matrix scaled when the aspect ratio is the same (each side within one pixel of the
// other side scaled, so the tolerance shrinks as the frame grows),
// distortion unchanged (it acts on normalized coordinates). INVALID_ARGUMENT for
// another aspect ratio (FRAME_SIZE_MISMATCH); `in` as is when it has no image size.
Result<Intrinsics> IntrinsicsForSize(const Intrinsics& in, int width, int height);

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
// ValidateId for a camera id, the one most requests carry.
inline Status ValidateCameraId(const std::string& id) {
  return ValidateId("camera id", id);
}

// The longest image side a camera may have, in pixels.
inline constexpr int kMaxImageSide = 20'000;

// Checks the numbers of a vision config against physical limits: focal lengths of 1 to
// 100,000 px (and 0.05 to 50 times the longer image side when the size is known),
// principal point inside the image (or within kMaxImageSide), distortion within +-10,000
// with a term count its model accepts, image size 0 x 0 (unknown) or 1 to kMaxImageSide,
// marker side 1 to 10,000 mm, ids >= 0. The dictionary name is checked by the vision
// module, which knows OpenCV's list.
Status ValidateVisionConfig(const VisionConfig& vision);

// Checks id, cell id, boundaries, minimum samples and vision config of a camera.
Status ValidateCamera(const Camera& camera);

}  // namespace luxpose
