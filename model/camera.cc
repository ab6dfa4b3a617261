#include "model/camera.h"

#include <cmath>
#include <sstream>

#include "common/text.h"
#include "model/light_ranges.h"
#include "model/regression.h"

namespace luxpose {

Status ValidateId(const std::string& what, const std::string& value) {
  auto bad = [&](const std::string& why) {
    return InvalidArgument(what + " " + Quoted(value) + " " + why +
                           "; accepted: 1 to 64 characters of A-Z a-z 0-9 . _ -");
  };
  if (value.empty())
    return InvalidArgument(
        what + " is empty; accepted: 1 to 64 characters of A-Z a-z 0-9 . _ -");
  if (value.size() > kMaxIdLength)
    return bad("is " + std::to_string(value.size()) + " characters long");
  for (char c : value) {
    bool ok = (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') ||
              (c >= '0' && c <= '9') || c == '.' || c == '_' || c == '-';
    if (!ok) return bad("holds a character outside the accepted set");
  }
  return Status::Ok();
}

Status CheckTextLength(const std::string& what, const std::string& value) {
  if (value.size() <= kMaxTextBytes) return Status::Ok();
  return InvalidArgument(what + " is " + std::to_string(value.size()) +
                         " bytes long; accepted: at most " +
                         std::to_string(kMaxTextBytes));
}

namespace {

Status CheckPositive(const std::string& field, double v, const std::string& accepted) {
  if (std::isfinite(v) && v > 0) return Status::Ok();
  std::ostringstream msg;
  msg << field << " " << v << " is not accepted; accepted: " << accepted;
  return InvalidArgument(msg.str());
}

}  // namespace

Status ValidateVisionConfig(const VisionConfig& vision) {
  const Intrinsics& in = vision.intrinsics;
  if (in.width <= 0 || in.height <= 0 || in.width > 20000 || in.height > 20000) {
    return InvalidArgument("image size " + std::to_string(in.width) + "x" +
                           std::to_string(in.height) +
                           " is not accepted; accepted: 1 to 20000 pixels each way");
  }
  LUXPOSE_RETURN_IF_ERROR(CheckPositive("intrinsics fx", in.fx, "a focal length > 0 px"));
  LUXPOSE_RETURN_IF_ERROR(CheckPositive("intrinsics fy", in.fy, "a focal length > 0 px"));
  if (!std::isfinite(in.cx) || in.cx < 0 || in.cx > in.width) {
    return InvalidArgument("intrinsics cx " + std::to_string(in.cx) +
                           " is outside the image; accepted: 0 to " +
                           std::to_string(in.width));
  }
  if (!std::isfinite(in.cy) || in.cy < 0 || in.cy > in.height) {
    return InvalidArgument("intrinsics cy " + std::to_string(in.cy) +
                           " is outside the image; accepted: 0 to " +
                           std::to_string(in.height));
  }
  for (double d : {in.k1, in.k2, in.p1, in.p2, in.k3}) {
    if (!std::isfinite(d))
      return InvalidArgument("distortion coefficients must be finite");
  }
  LUXPOSE_RETURN_IF_ERROR(
      CheckPositive("marker side_mm", vision.marker.side_mm, "a side length > 0 mm"));
  for (int id : vision.marker.ids) {
    if (id < 0) {
      return InvalidArgument("marker id " + std::to_string(id) +
                             " is negative; accepted: >= 0");
    }
  }
  return Status::Ok();
}

Status ValidateCamera(const Camera& camera) {
  LUXPOSE_RETURN_IF_ERROR(ValidateId("camera id", camera.id));
  if (!camera.cell_id.empty())
    LUXPOSE_RETURN_IF_ERROR(ValidateId("cell id", camera.cell_id));
  LUXPOSE_RETURN_IF_ERROR(CheckTextLength("description", camera.description));
  LUXPOSE_ASSIGN_OR_RETURN(auto ranges, LightRanges::Make(camera.boundaries_lux));
  if (camera.min_samples_per_range < kMinSamplesFloor ||
      camera.min_samples_per_range > kMaxMinSamplesPerRange) {
    return InvalidArgument(
        "min_samples_per_range " + std::to_string(camera.min_samples_per_range) +
        " is not accepted; accepted: " + std::to_string(kMinSamplesFloor) +
        " (coefficients + 1) to " + std::to_string(kMaxMinSamplesPerRange));
  }
  if (camera.vision) LUXPOSE_RETURN_IF_ERROR(ValidateVisionConfig(*camera.vision));
  return Status::Ok();
}

}  // namespace luxpose
