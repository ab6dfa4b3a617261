#include "client/answer_json.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <string>
#include <vector>

namespace luxpose {

using nlohmann::json;

namespace {

json Number(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

}  // namespace

json ToJson(const v1::Camera& c) {
  if (!c.has_intrinsics()) return ProtoJson(c);
  const bool fisheye = c.intrinsics().distortion_model() == v1::DISTORTION_MODEL_FISHEYE;
  return ProtoJsonWith(
      c, {{"intrinsics",
           {{"distortion_model", fisheye ? "fisheye" : "radial_tangential"}}}});
}

namespace {

json PredictionExtras(const v1::Prediction& p) {
  const bool z = p.confidence() > 0, x = p.x_sd_mm() > 0, y = p.y_sd_mm() > 0;
  json j = {{"measured_x_mm", p.measured().x_mm()},
            {"measured_y_mm", p.measured().y_mm()},
            {"measured_z_mm", p.measured().z_mm()},
            {"lux", p.measured().lux()},
            {"z_lo_mm", NullIf(!z, p.z_lo_mm())},
            {"z_hi_mm", NullIf(!z, p.z_hi_mm())},
            {"confidence", NullIf(!z, p.confidence())},
            {"z_sd_mm", NullIf(!z, p.z_sd_mm())},
            {"x_lo_mm", NullIf(!x, p.x_lo_mm())},
            {"x_hi_mm", NullIf(!x, p.x_hi_mm())},
            {"x_sd_mm", NullIf(!x, p.x_sd_mm())},
            {"y_lo_mm", NullIf(!y, p.y_lo_mm())},
            {"y_hi_mm", NullIf(!y, p.y_hi_mm())},
            {"y_sd_mm", NullIf(!y, p.y_sd_mm())},
            {"robot_x_mm", NullIf(!p.has_robot_x_mm(), p.robot_x_mm())},
            {"robot_y_mm", NullIf(!p.has_robot_y_mm(), p.robot_y_mm())},
            {"robot_z_mm", NullIf(!p.has_robot_z_mm(), p.robot_z_mm())},
            {"robot", nullptr}};
  if (!p.has_robot_x_mm()) return j;
  auto point = [](bool has, const v1::Point3& e) {
    return NullIf(!has, {e.x_mm(), e.y_mm(), e.z_mm()});
  };
  j["robot"] = {{"x_mm", p.robot_x_mm()},
                {"y_mm", p.robot_y_mm()},
                {"z_mm", p.robot_z_mm()},
                {"covariance_mm2", std::vector<double>(p.robot_covariance_mm2().begin(),
                                                       p.robot_covariance_mm2().end())},
                {"z_lo", point(p.has_robot_z_lo(), p.robot_z_lo())},
                {"z_hi", point(p.has_robot_z_hi(), p.robot_z_hi())},
                {"extrinsics_id", p.extrinsics_id()}};
  return j;
}

}  // namespace

json ToJson(const v1::Prediction& p) { return ProtoJsonWith(p, PredictionExtras(p)); }

json ToJson(const v1::VerifyResponse& r) {
  return ProtoJsonWith(
      r, {{"answers", EachJson(r.answers(), [](const v1::VerifyAnswer& a) {
             json j = {{"refusal", NullIf(a.refusal().empty(), a.refusal())}};
             if (a.has_prediction()) j["prediction"] = PredictionExtras(a.prediction());
             return j;
           })}});
}

json ToJson(const v1::DriftResponse& r) {
  return ProtoJsonWith(
      r, {{"versions", EachJson(r.versions(), [](const v1::VersionDrift& d) {
             return json{{"lux_span", {Number(d.lux_min()), Number(d.lux_max())}},
                         {"z_span_mm", {Number(d.z_min_mm()), Number(d.z_max_mm())}},
                         {"trained_lux_span",
                          {Number(d.trained_lux_min()), Number(d.trained_lux_max())}},
                         {"trained_z_span_mm",
                          {Number(d.trained_z_min_mm()), Number(d.trained_z_max_mm())}}};
           })}});
}

namespace {

// "candidate_better" for COMPARE_VERDICT_CANDIDATE_BETTER.
std::string VerdictName(v1::CompareVerdict v) {
  std::string name = v1::CompareVerdict_Name(v);
  const std::string prefix = "COMPARE_VERDICT_";
  if (name.rfind(prefix, 0) == 0) name = name.substr(prefix.size());
  std::transform(name.begin(), name.end(), name.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return name;
}

// The extrinsics' translation as [x, y, z]; null for none.
json ExtrinsicsExtras(bool has, const v1::Extrinsics& e) {
  if (!has) return nullptr;
  const v1::Point3& t = e.translation();
  return {{"translation_mm", {t.x_mm(), t.y_mm(), t.z_mm()}}};
}

}  // namespace

json ToJson(const v1::CompareResponse& r) {
  return ProtoJsonWith(r, {{"difference_95_mm",
                            {Number(r.difference_lo_mm()), Number(r.difference_hi_mm())}},
                           {"verdict", VerdictName(r.verdict())}});
}

json ToJson(const v1::ExtrinsicsResponse& r) {
  return ProtoJsonWith(
      r, {{"extrinsics", ExtrinsicsExtras(r.has_extrinsics(), r.extrinsics())}});
}

json ToJson(const v1::ExtrinsicsHistory& h) {
  return ProtoJsonWith(
      h, {{"changes", EachJson(h.changes(), [](const v1::ExtrinsicsChange& c) {
             return json{
                 {"extrinsics", ExtrinsicsExtras(c.has_extrinsics(), c.extrinsics())}};
           })}});
}

json ToJson(const v1::UploadRunResponse& r) {
  return ProtoJsonWith(
      r, {{"detections", EachJson(r.detections(), [](const v1::StopDetection& d) {
             return json{{"frames_dropped", d.frames() - d.frames_used()}};
           })}});
}

namespace {

json MarkerExtras(const v1::MarkerDetection& m) {
  return {{"rotation_rodrigues", {m.rx(), m.ry(), m.rz()}}};
}

}  // namespace

json ToJson(const v1::DetectResponse& d) {
  return ProtoJsonWith(d, {{"markers", EachJson(d.markers(), MarkerExtras)}});
}

json ToJson(const v1::FramePredictResponse& r) {
  json j = ProtoJsonWith(
      r, {{"markers", EachJson(r.markers(), [](const v1::MarkerPrediction& m) {
             json flat = ToJson(m.prediction());
             flat["id"] = m.detection().id();
             flat["detection"] = MarkerExtras(m.detection());
             flat["prediction"] = PredictionExtras(m.prediction());
             return flat;
           })}});
  if (r.markers().empty()) return j;
  const json first = j["markers"][0];
  for (auto it = first.begin(); it != first.end(); ++it)
    if (!j.contains(it.key())) j[it.key()] = *it;
  return j;
}

}  // namespace luxpose
