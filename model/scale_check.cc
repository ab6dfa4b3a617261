#include "model/scale_check.h"

#include <cmath>
#include <cstdio>

#include "model/median.h"

namespace luxpose {
namespace {

bool Within(double ratio) { return std::abs(ratio - 1) <= kScaleTolerance; }

// Three significant digits: "1.25", "0.903", "40".
std::string Sig(double v, int digits = 3) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

std::string StopsOf(const ScaleReading& r) {
  return "median of " + std::to_string(r.stops) + " stops measured from frames";
}

// A length the operator would write down: whole above 10, else two digits.
std::string Rounded(double v) {
  char buf[32];
  if (std::abs(v) >= 10) {
    std::snprintf(buf, sizeof buf, "%.0f", v);
  } else {
    std::snprintf(buf, sizeof buf, "%.2g", v);
  }
  return buf;
}

// " (where)", or nothing when `where` is empty.
std::string Where(const std::string& where) {
  return where.empty() ? std::string() : " (" + where + ")";
}

std::string MarkerQuestion(const RegisteredScale& c, double ratio) {
  return "is the marker " + Rounded(c.marker_mm / ratio) + " mm, not " +
         Rounded(c.marker_mm) + "?" + Where(c.marker_where);
}

std::string FocalQuestion(const RegisteredScale& c, double ratio) {
  return "is the focal length " + Rounded(c.focal_px / ratio) + " px, not " +
         Rounded(c.focal_px) + "?" + Where(c.focal_where);
}

}  // namespace

std::optional<RegisteredScale> RegisteredScaleOf(const Camera& camera) {
  if (!camera.vision) return std::nullopt;
  return RegisteredScale{camera.vision->marker.side_mm, camera.vision->intrinsics.fx, "",
                         ""};
}

std::optional<ScaleReading> ReadScale(const std::vector<Sample>& samples) {
  std::vector<double> depth, lateral;
  for (const Sample& s : samples) {
    if (!s.detection || s.true_z_mm <= 0) continue;
    depth.push_back(s.measured.z_mm / s.true_z_mm);
    if (std::abs(s.true_x_mm) >= kMinLateralMm)
      lateral.push_back(s.measured.x_mm / s.true_x_mm);
    if (std::abs(s.true_y_mm) >= kMinLateralMm)
      lateral.push_back(s.measured.y_mm / s.true_y_mm);
  }
  if (depth.size() < kMinScaleStops) return std::nullopt;
  ScaleReading r;
  r.stops = depth.size();
  r.depth_ratio = Median(depth);
  r.lateral_readings = lateral.size();
  if (lateral.size() >= kMinScaleStops) r.lateral_ratio = Median(lateral);
  return r;
}

std::optional<std::string> ScaleWarning(const ScaleReading& r, const RegisteredScale& c) {
  const double d = r.depth_ratio;
  const std::string depth = "measured depth is " + Sig(d) + "x the true depth";
  if (!r.lateral_ratio) {
    if (Within(d)) return std::nullopt;
    return depth + " (" + StopsOf(r) + "): " + MarkerQuestion(c, d) + " Or " +
           FocalQuestion(c, d) + " A run that moves x or y tells the two apart.";
  }
  const double l = *r.lateral_ratio;
  if (Within(d) && Within(l)) return std::nullopt;
  const std::string lateral = "lateral position " + Sig(l) + "x the true one";
  if (std::abs(l - d) <= kScaleTolerance * d)
    return depth + " and " + lateral + " (" + StopsOf(r) + "): " + MarkerQuestion(c, l);
  if (Within(l))
    return depth + " while lateral position is right (" + StopsOf(r) +
           "): " + FocalQuestion(c, d);
  return depth + " and " + lateral + " (" + StopsOf(r) +
         "): check the camera's marker side and intrinsics, and the rail's true "
         "positions (in the camera's frame, mm)";
}

std::vector<std::string> ScaleWarnings(const std::vector<Sample>& samples,
                                       const RegisteredScale& registered) {
  auto reading = ReadScale(samples);
  if (!reading) return {};
  auto warning = ScaleWarning(*reading, registered);
  if (!warning) return {};
  return {*warning};
}

}  // namespace luxpose
