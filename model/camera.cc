#include "model/camera.h"

#include <algorithm>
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

Status CheckWithin(const std::string& field, double v, double lo, double hi,
                   const std::string& accepted) {
  if (std::isfinite(v) && v >= lo && v <= hi) return Status::Ok();
  return InvalidArgument(field + " " + ShowNumber(v, 6) +
                         " is not accepted; accepted: " + accepted);
}

// A focal length a lens can have: 1 to 100,000 px, and, for a known image size, 0.05 to
// 50 times its longer side (from a fisheye to a long telephoto).
Status CheckFocal(const char* name, double f, const Intrinsics& in) {
  const std::string field = std::string("intrinsics ") + name;
  LUXPOSE_RETURN_IF_ERROR(
      CheckWithin(field, f, 1, 1e5, "a focal length of 1 to 100000 px"));
  if (!in.HasImageSize()) return Status::Ok();
  const double side = std::max(in.width, in.height);
  return CheckWithin(field, f, 0.05 * side, 50 * side,
                     "0.05 to 50 times the image's longer side (" +
                         std::to_string(static_cast<int>(side)) + " px)");
}

}  // namespace

const char* AcceptedDistortionTerms(DistortionModel model) {
  return model == DistortionModel::kFisheye ? "4" : "0, 4, 5, 8, 12 or 14";
}

bool IsAcceptedDistortionTerms(DistortionModel model, size_t terms) {
  if (model == DistortionModel::kFisheye) return terms == 4;
  return terms == 0 || terms == 4 || terms == 5 || terms == 8 || terms == 12 ||
         terms == 14;
}

const char* DistortionModelName(DistortionModel model) {
  return model == DistortionModel::kFisheye ? "fisheye" : "radial_tangential";
}

std::optional<DistortionModel> ParseDistortionModel(const std::string& name) {
  if (name == "radial_tangential" || name == "plumb_bob" || name == "rational_polynomial")
    return DistortionModel::kRadialTangential;
  if (name == "fisheye" || name == "equidistant") return DistortionModel::kFisheye;
  return std::nullopt;
}

Result<Intrinsics> IntrinsicsForSize(const Intrinsics& in, int width, int height) {
  if (!in.HasImageSize() || (width == in.width && height == in.height)) return in;
  // Same aspect: each side scaled from the other lands within one pixel, so that a
  // frame resized from an odd side (400x309 to 200x154, the floor of half) is taken.
  // Each axis keeps its own scale, as a resize of the image to that size makes it.
  double s = static_cast<double>(width) / in.width;
  double t = static_cast<double>(height) / in.height;
  if (std::abs(in.height * s - height) > 1.0 || std::abs(in.width * t - width) > 1.0) {
    return InvalidArgument(
        "frame is " + std::to_string(width) + "x" + std::to_string(height) +
            " pixels, but the camera's intrinsics are for " + std::to_string(in.width) +
            "x" + std::to_string(in.height) +
            "; accepted: that size or another of the same aspect ratio",
        ErrorInfo{"FRAME_SIZE_MISMATCH", {}});
  }
  Intrinsics out = in;
  // Pixel centres sit at integer coordinates: the image's corner (-0.5, -0.5) maps to
  // itself.
  out.fx = in.fx * s;
  out.fy = in.fy * t;
  out.cx = (in.cx + 0.5) * s - 0.5;
  out.cy = (in.cy + 0.5) * t - 0.5;
  out.width = width;
  out.height = height;
  return out;
}

namespace {

Status ValidateImageSize(const Intrinsics& in) {
  if (in.width == 0 && in.height == 0) return Status::Ok();
  if (in.width <= 0 || in.height <= 0 || in.width > kMaxImageSide ||
      in.height > kMaxImageSide) {
    return InvalidArgument("image size " + std::to_string(in.width) + "x" +
                           std::to_string(in.height) +
                           " is not accepted; accepted: 1 to 20000 pixels each way, or "
                           "0x0 when the first frame sets it");
  }
  return Status::Ok();
}

Status ValidatePrincipalPoint(const char* name, double c, int size) {
  if (std::isfinite(c) && c >= 0 && c <= (size == 0 ? kMaxImageSide : size))
    return Status::Ok();
  return InvalidArgument(
      std::string("intrinsics ") + name + " " + ShowNumber(c, 6) +
      " is outside the image; accepted: 0 to " +
      (size == 0 ? std::string("the image size") : std::to_string(size)));
}

Status ValidateDistortion(const Intrinsics& in) {
  if (!IsAcceptedDistortionTerms(in.model, in.distortion.size())) {
    return InvalidArgument(std::to_string(in.distortion.size()) + " " +
                           DistortionModelName(in.model) +
                           " distortion coefficients are not accepted; accepted: " +
                           AcceptedDistortionTerms(in.model));
  }
  for (double d : in.distortion) {
    if (!std::isfinite(d) || std::abs(d) > 1e4)
      return InvalidArgument("distortion coefficients must be finite, within +-10000");
  }
  return Status::Ok();
}

}  // namespace

Status ValidateVisionConfig(const VisionConfig& vision) {
  const Intrinsics& in = vision.intrinsics;
  LUXPOSE_RETURN_IF_ERROR(ValidateImageSize(in));
  LUXPOSE_RETURN_IF_ERROR(CheckFocal("fx", in.fx, in));
  LUXPOSE_RETURN_IF_ERROR(CheckFocal("fy", in.fy, in));
  LUXPOSE_RETURN_IF_ERROR(ValidatePrincipalPoint("cx", in.cx, in.width));
  LUXPOSE_RETURN_IF_ERROR(ValidatePrincipalPoint("cy", in.cy, in.height));
  LUXPOSE_RETURN_IF_ERROR(ValidateDistortion(in));
  LUXPOSE_RETURN_IF_ERROR(CheckWithin("marker side_mm", vision.marker.side_mm, 1, 10'000,
                                      "a side length of 1 to 10000 mm"));
  for (int id : vision.marker.ids) {
    if (id < 0) {
      return InvalidArgument("marker id " + std::to_string(id) +
                             " is negative; accepted: >= 0");
    }
  }
  return Status::Ok();
}

Status ValidateCamera(const Camera& camera) {
  LUXPOSE_RETURN_IF_ERROR(ValidateCameraId(camera.id));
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
