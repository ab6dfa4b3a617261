#include "model/camera.h"

#include "model/light_ranges.h"
#include "model/regression.h"

namespace luxpose {

Status ValidateId(const std::string& what, const std::string& value) {
  auto bad = [&](const std::string& why) {
    return InvalidArgument(what + " '" + value + "' " + why +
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

Status ValidateCamera(const Camera& camera) {
  LUXPOSE_RETURN_IF_ERROR(ValidateId("camera id", camera.id));
  if (!camera.cell_id.empty())
    LUXPOSE_RETURN_IF_ERROR(ValidateId("cell id", camera.cell_id));
  if (camera.description.size() > 1024) {
    return InvalidArgument("description is " + std::to_string(camera.description.size()) +
                           " bytes long; accepted: at most 1024");
  }
  auto ranges = LightRanges::Make(camera.boundaries_lux);
  if (!ranges.ok()) return ranges.status();
  if (camera.min_samples_per_range < kMinSamplesFloor) {
    return InvalidArgument("min_samples_per_range " +
                           std::to_string(camera.min_samples_per_range) +
                           " is too small; accepted: at least " +
                           std::to_string(kMinSamplesFloor) + " (coefficients + 1)");
  }
  return Status::Ok();
}

}  // namespace luxpose
