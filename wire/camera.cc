#include "wire/camera.h"

#include <algorithm>

namespace luxpose::wire {

// The deprecated k1..k3 fields are read and written here only.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wdeprecated-declarations"
std::array<double, 5> LegacyTerms(const v1::Intrinsics& i) {
  return {i.k1(), i.k2(), i.p1(), i.p2(), i.k3()};
}

namespace {

void SetLegacyTerms(const Intrinsics& in, v1::Intrinsics* i) {
  i->set_k1(in.Coefficient(0));
  i->set_k2(in.Coefficient(1));
  i->set_p1(in.Coefficient(2));
  i->set_p2(in.Coefficient(3));
  i->set_k3(in.Coefficient(4));
}

}  // namespace
#pragma GCC diagnostic pop

void ToProto(const Intrinsics& in, v1::Intrinsics* i) {
  i->set_fx(in.fx);
  i->set_fy(in.fy);
  i->set_cx(in.cx);
  i->set_cy(in.cy);
  if (in.model == DistortionModel::kRadialTangential) SetLegacyTerms(in, i);
  for (double d : in.distortion) i->add_distortion(d);
  i->set_distortion_model(in.model == DistortionModel::kFisheye
                              ? v1::DISTORTION_MODEL_FISHEYE
                              : v1::DISTORTION_MODEL_RADIAL_TANGENTIAL);
  i->set_width(in.width);
  i->set_height(in.height);
}

Intrinsics FromProto(const v1::Intrinsics& i) {
  Intrinsics in{i.fx(), i.fy(), i.cx(), i.cy(), {}, i.width(), i.height()};
  in.model = i.distortion_model() == v1::DISTORTION_MODEL_FISHEYE
                 ? DistortionModel::kFisheye
                 : DistortionModel::kRadialTangential;
  in.distortion.assign(i.distortion().begin(), i.distortion().end());
  const std::array<double, 5> legacy = LegacyTerms(i);
  const bool legacy_terms =
      std::any_of(legacy.begin(), legacy.end(), [](double t) { return t != 0; });
  if (in.distortion.empty() && in.model == DistortionModel::kRadialTangential &&
      legacy_terms) {
    in.distortion.assign(legacy.begin(), legacy.end());
  }
  return in;
}

std::optional<VisionConfig> VisionFromProto(const v1::Camera& p) {
  if (!p.has_intrinsics() && !p.has_marker()) return std::nullopt;
  VisionConfig v;
  v.intrinsics = FromProto(p.intrinsics());
  v.marker.dictionary = p.marker().dictionary();
  v.marker.ids.assign(p.marker().marker_ids().begin(), p.marker().marker_ids().end());
  v.marker.side_mm = p.marker().side_mm();
  return v;
}

void ToProto(const VisionConfig& v, v1::Camera* p) {
  ToProto(v.intrinsics, p->mutable_intrinsics());
  v1::MarkerSpec* m = p->mutable_marker();
  m->set_dictionary(v.marker.dictionary);
  for (int id : v.marker.ids) m->add_marker_ids(id);
  m->set_side_mm(v.marker.side_mm);
}

Camera FromProto(const v1::Camera& p) {
  Camera c;
  c.id = p.id();
  c.cell_id = p.cell_id();
  c.description = p.description();
  if (p.boundaries_lux_size() > 0) {
    c.boundaries_lux.assign(p.boundaries_lux().begin(), p.boundaries_lux().end());
  }
  c.min_samples_per_range = p.min_samples_per_range() == 0 ? kDefaultMinSamplesPerRange
                                                           : p.min_samples_per_range();
  c.vision = VisionFromProto(p);
  return c;
}

Status CheckEnums(const v1::Camera& p) {
  if (v1::DistortionModel_IsValid(p.intrinsics().distortion_model())) return Status::Ok();
  return InvalidArgument(
      "intrinsics.distortion_model " + std::to_string(p.intrinsics().distortion_model()) +
      " is not defined; accepted: 0 (RADIAL_TANGENTIAL) or 1 (FISHEYE)");
}

void ToProto(const Camera& c, int64_t serving_version,
             const std::map<std::string, int64_t>& aliases, v1::Camera* p) {
  p->set_id(c.id);
  p->set_cell_id(c.cell_id);
  p->set_description(c.description);
  for (double b : c.boundaries_lux) p->add_boundaries_lux(b);
  p->set_min_samples_per_range(c.min_samples_per_range);
  p->set_created_at_unix(c.created_at_unix);
  p->set_serving_version(serving_version);
  for (const auto& [name, version] : aliases) (*p->mutable_aliases())[name] = version;
  if (c.vision) ToProto(*c.vision, p);
}

void ToProto(const Run& r, v1::Run* p) {
  p->set_id(r.id);
  p->set_camera_id(r.camera_id);
  p->set_note(r.meta.note);
  p->set_source_file(r.meta.source_file);
  p->set_idempotency_key(r.meta.idempotency_key);
  p->set_created_at_unix(r.created_at_unix);
  p->set_samples(r.samples);
  p->set_lux_min(r.lux_min);
  p->set_lux_max(r.lux_max);
  p->set_measured_z_min_mm(r.measured_z_min_mm);
  p->set_measured_z_max_mm(r.measured_z_max_mm);
}

void ToProto(const CameraDeletion& d, v1::DeleteCameraResponse* p) {
  p->set_runs_deleted(d.runs);
  p->set_samples_deleted(d.samples);
  p->set_versions_deleted(d.versions);
}

}  // namespace luxpose::wire
