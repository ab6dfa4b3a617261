// The rig simulator: renders what a camera sees of a marker on a rail stop, through the
// camera's intrinsics, under a given light. The stand-in for the CNC rail in tests and
// the demo.
//
// Lighting model (lux at the marker -> image), chosen to behave like a webcam's
// auto-exposure that does not quite keep up:
//   white level  W(lux) = 255 * (lux / 100)^0.8   (123 at 40 lux, 255 at 100, 630 at 310)
//   black level  B(lux) = 8 + 0.04 * W             (flare)
//   optics blur  sigma  = 0.8 + 1.2 * sqrt(40 / lux) px   (darker: longer exposure)
//   sensor noise sigma  = 1.5 + 5.0 * sqrt(40 / lux) grey levels (darker: more gain)
//   autofocus    frame f after the rail stops adds a blur of 3 * exp(-f / 2) px
//                (settling; with one frame per stop, the frame is the settled one)
// The image is B + (W - B) * albedo, blurred, noised, then clipped to 0..255. Above
// about 100 lux the white quiet zone saturates; clipping a blurred edge moves it into
// the black border. The marker then looks smaller, so it reads too far. The error
// grows with the blur relative to the marker's size in pixels, which is roughly with
// the square of the distance. The tracker thus errs in z the way the published one
// did: too far, more with distance, and shifting with the light.
//
// Deterministic: the same options and RNG state give the same pixels.
#pragma once

#include <opencv2/core.hpp>
#include <string>

#include "model/camera.h"

namespace luxpose::rig {

struct RigScene {
  Intrinsics intrinsics{1000, 1000, 640, 360, {}, 1280, 720};
  // Any name vision::FindDictionary knows; marker_mm is its detected square's side.
  std::string dictionary = "DICT_6X6_250";
  int marker_id = 0;
  double marker_mm = 40;
  // White margin around the marker's black border, in marker cells.
  double quiet_zone_cells = 1;
  // The part the marker is stuck on: a grey face this many marker sides wide.
  double part_sides = 3;
  // Rotation of the marker about the vertical axis, degrees (0: facing the camera).
  double yaw_deg = 0;
};

struct MarkerPlacement {
  double x_mm = 0, y_mm = 0, z_mm = 500;
  // false: no marker in the scene at all (background only).
  bool present = true;
};

struct Light {
  double lux = 150;
  // No blur, noise, flare or clipping: the geometry alone.
  bool ideal = false;
  // Index of the frame since the rail stopped (autofocus settling blur).
  static constexpr int kSettled = 1000;
  int frame_in_stop = kSettled;
};

// An 8-bit gray frame of intrinsics.width x intrinsics.height.
cv::Mat RenderFrame(const RigScene& scene, const MarkerPlacement& where,
                    const Light& light, cv::RNG& rng);

}  // namespace luxpose::rig
