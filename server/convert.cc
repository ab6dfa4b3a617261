#include "server/convert.h"

#include <algorithm>

namespace luxpose::server {
namespace {

void ToProto(const Figures& f, v1::Figures* p) {
  p->set_samples(static_cast<int64_t>(f.samples));
  p->set_r2(f.r2);
  p->set_mae_mm(f.mae_mm);
  p->set_rmse_mm(f.rmse_mm);
  p->set_reduction_pct(f.reduction_pct);
}

void ToProto(const LinearFit& f, v1::Fit* p) {
  v1::Coefficients* c = p->mutable_coef();
  c->set_intercept(f.coef.intercept);
  c->set_x(f.coef.x);
  c->set_y(f.coef.y);
  c->set_z(f.coef.z);
  c->set_lux(f.coef.lux);
  c->set_z2(f.coef.z2);
  c->set_lux_z(f.coef.lux_z);
  for (const auto& d : f.dropped_features) p->add_dropped_features(d);
  ToProto(f.figures, p->mutable_figures());
  p->set_lux_min(f.span.lux_min);
  p->set_lux_max(f.span.lux_max);
  p->set_measured_z_min_mm(f.span.z_min_mm);
  p->set_measured_z_max_mm(f.span.z_max_mm);
}

void ToProto(const Lateral& l, v1::Lateral* p) {
  p->set_corrected(l.corrected);
  p->set_note(l.note);
  ToProto(l.in_sample, p->mutable_in_sample());
  ToProto(l.holdout, p->mutable_holdout());
}

template <typename Repeated>
void AddNames(const FeatureSet& f, Repeated* out) {
  for (const std::string& n : f.Names()) out->Add(std::string(n));
}

}  // namespace

namespace {

Figures FiguresFromProto(const v1::Figures& p) {
  return {static_cast<size_t>(p.samples()), p.r2(), p.mae_mm(), p.rmse_mm(),
          p.reduction_pct()};
}

LinearFit FitFromProto(const v1::Fit& p) {
  LinearFit f;
  f.coef = {p.coef().intercept(), p.coef().x(),  p.coef().y(),    p.coef().z(),
            p.coef().lux(),       p.coef().z2(), p.coef().lux_z()};
  f.dropped_features.assign(p.dropped_features().begin(), p.dropped_features().end());
  f.span = {p.lux_min(), p.lux_max(), p.measured_z_min_mm(), p.measured_z_max_mm()};
  f.figures = FiguresFromProto(p.figures());
  return f;
}

Lateral LateralFromProto(const v1::Lateral& p) {
  return {p.corrected(), p.note(), FiguresFromProto(p.in_sample()),
          FiguresFromProto(p.holdout())};
}

Result<FeatureSet> FeaturesFromProto(
    const google::protobuf::RepeatedPtrField<std::string>& f) {
  if (f.empty()) return FeatureSet();  // versions from before feature sets
  return FeatureSet::FromNames({f.begin(), f.end()});
}

}  // namespace

Result<ModelVersion> FromProto(const v1::ModelVersion& p) {
  auto ranges = LightRanges::Make({p.boundaries_lux().begin(), p.boundaries_lux().end()});
  if (!ranges.ok()) return ranges.status();
  ModelVersion m;
  m.camera_id = p.camera_id();
  m.version = p.version();
  m.trained_at_unix = p.trained_at_unix();
  m.run_ids.assign(p.run_ids().begin(), p.run_ids().end());
  m.server_build = p.server_build();
  if (p.has_origin()) {
    m.origin =
        Origin{p.origin().camera_id(), p.origin().version(), p.origin().server_build(),
               p.origin().trained_at_unix(), p.origin().imported_at_unix()};
  }
  m.light_ranges = *ranges;
  m.sample_count = static_cast<size_t>(p.sample_count());
  for (const v1::RangeModel& r : p.ranges()) {
    RangeModel rm;
    rm.samples = static_cast<size_t>(r.samples());
    rm.skipped_reason = r.skipped_reason();
    if (r.has_fit()) rm.fit = FitFromProto(r.fit());
    if (r.has_x_fit()) rm.x_fit = FitFromProto(r.x_fit());
    if (r.has_y_fit()) rm.y_fit = FitFromProto(r.y_fit());
    m.ranges.push_back(std::move(rm));
  }
  m.simple = FitFromProto(p.simple());
  m.raw = FiguresFromProto(p.raw());
  m.ranged = FiguresFromProto(p.ranged());
  m.holdout.scheme = p.holdout().scheme();
  m.holdout.folds = p.holdout().folds();
  m.holdout.raw = FiguresFromProto(p.holdout().raw());
  m.holdout.simple = FiguresFromProto(p.holdout().simple());
  m.holdout.ranged = FiguresFromProto(p.holdout().ranged());
  m.holdout.nested = FiguresFromProto(p.holdout().nested());
  if (!p.method().empty()) {
    auto method = ParseMethod(p.method());
    if (!method.ok()) return method.status();
    m.method = *method;
  }
  auto features = FeaturesFromProto(p.features());
  if (!features.ok()) return features.status();
  m.features = *features;
  for (const v1::Candidate& c : p.candidates()) {
    Candidate k;
    auto cm = ParseMethod(c.method());
    auto cf = FeaturesFromProto(c.features());
    if (!cm.ok()) return cm.status();
    if (!cf.ok()) return cf.status();
    k.method = *cm;
    k.features = *cf;
    k.boundaries.assign(c.boundaries_lux().begin(), c.boundaries_lux().end());
    k.in_sample = FiguresFromProto(c.in_sample());
    k.holdout = FiguresFromProto(c.holdout());
    k.nested = FiguresFromProto(c.nested());
    k.chosen = c.chosen();
    k.served = c.served();
    m.candidates.push_back(std::move(k));
  }
  for (const v1::MethodSummary& ms : p.methods()) {
    MethodSummary k;
    auto km = ParseMethod(ms.method());
    auto kf = FeaturesFromProto(ms.features());
    if (!km.ok()) return km.status();
    if (!kf.ok()) return kf.status();
    k.method = *km;
    k.features = *kf;
    k.boundaries.assign(ms.boundaries_lux().begin(), ms.boundaries_lux().end());
    k.nested = FiguresFromProto(ms.nested());
    m.methods.push_back(std::move(k));
  }
  m.lateral_x = LateralFromProto(p.lateral_x());
  m.lateral_y = LateralFromProto(p.lateral_y());
  const v1::IntervalCalibration& ic = p.interval();
  m.interval.abs_residuals.assign(ic.abs_residuals_mm().begin(),
                                  ic.abs_residuals_mm().end());
  m.interval.count = static_cast<size_t>(ic.count());
  m.interval.confidence = ic.confidence();
  m.interval.coverage = ic.coverage();
  if (!std::is_sorted(m.interval.abs_residuals.begin(), m.interval.abs_residuals.end()) ||
      m.interval.abs_residuals.size() > IntervalCalibration::kMaxStored ||
      m.interval.abs_residuals.size() > m.interval.count ||
      (m.interval.count > 0 && m.interval.abs_residuals.empty())) {
    return InvalidArgument(
        "interval.abs_residuals_mm must be sorted ascending, at most " +
        std::to_string(IntervalCalibration::kMaxStored) +
        " and at most interval.count (" + std::to_string(m.interval.count) +
        ") values, and not empty when count > 0");
  }
  return m;
}

std::optional<VisionConfig> VisionFromProto(const v1::Camera& p) {
  if (!p.has_intrinsics() && !p.has_marker()) return std::nullopt;
  const v1::Intrinsics& i = p.intrinsics();
  VisionConfig v;
  v.intrinsics = {i.fx(), i.fy(), i.cx(), i.cy(),    i.k1(),    i.k2(),
                  i.p1(), i.p2(), i.k3(), i.width(), i.height()};
  v.marker.dictionary = p.marker().dictionary();
  v.marker.ids.assign(p.marker().marker_ids().begin(), p.marker().marker_ids().end());
  v.marker.side_mm = p.marker().side_mm();
  return v;
}

vision::FrameView FromProto(const v1::Frame& p) {
  vision::FrameView f;
  if (p.has_raw()) {
    f.width = p.raw().width();
    f.height = p.raw().height();
    f.channels = p.raw().channels();
    f.pixels = p.raw().pixels();
  } else {
    f.encoded = p.encoded();
  }
  return f;
}

void ToProto(const vision::MarkerPose& m, v1::MarkerDetection* p) {
  p->set_id(m.id);
  p->set_x_mm(m.x_mm);
  p->set_y_mm(m.y_mm);
  p->set_z_mm(m.z_mm);
  p->set_rx(m.rvec[0]);
  p->set_ry(m.rvec[1]);
  p->set_rz(m.rvec[2]);
  p->set_reprojection_px(m.reprojection_px);
  p->set_ambiguity(m.ambiguity);
  p->set_side_px(m.side_px);
  p->set_tracked(m.tracked);
}

void ToProto(const vision::Detection& d, v1::DetectResponse* p) {
  for (const auto& m : d.markers) ToProto(m, p->add_markers());
  p->set_rejected_candidates(d.rejected_candidates);
  p->set_found(d.FirstTracked() != nullptr);
}

void ToProto(const FramePrediction& f, double lux, v1::FramePredictResponse* p) {
  for (const MarkerCorrection& m : f.markers) {
    v1::MarkerPrediction* mp = p->add_markers();
    ToProto(m.pose, mp->mutable_detection());
    ToProto(m.outcome, {m.pose.x_mm, m.pose.y_mm, m.pose.z_mm, lux},
            mp->mutable_prediction());
  }
  p->set_rejected_candidates(f.rejected_candidates);
  p->set_found(!f.markers.empty());
}

void ToProto(const Measurement& m, v1::Measurement* p) {
  p->set_x_mm(m.x_mm);
  p->set_y_mm(m.y_mm);
  p->set_z_mm(m.z_mm);
  p->set_lux(m.lux);
}

void ToProto(const CameraView& c, v1::Camera* p) {
  p->set_id(c.camera.id);
  p->set_cell_id(c.camera.cell_id);
  p->set_description(c.camera.description);
  for (double b : c.camera.boundaries_lux) p->add_boundaries_lux(b);
  p->set_min_samples_per_range(c.camera.min_samples_per_range);
  p->set_created_at_unix(c.camera.created_at_unix);
  p->set_serving_version(c.serving_version);
  for (const auto& [name, version] : c.aliases) (*p->mutable_aliases())[name] = version;
  if (c.camera.vision) {
    const Intrinsics& in = c.camera.vision->intrinsics;
    v1::Intrinsics* i = p->mutable_intrinsics();
    i->set_fx(in.fx);
    i->set_fy(in.fy);
    i->set_cx(in.cx);
    i->set_cy(in.cy);
    i->set_k1(in.k1);
    i->set_k2(in.k2);
    i->set_p1(in.p1);
    i->set_p2(in.p2);
    i->set_k3(in.k3);
    i->set_width(in.width);
    i->set_height(in.height);
    const MarkerSpec& m = c.camera.vision->marker;
    p->mutable_marker()->set_dictionary(m.dictionary);
    for (int id : m.ids) p->mutable_marker()->add_marker_ids(id);
    p->mutable_marker()->set_side_mm(m.side_mm);
  }
}

void ToProto(const storage::Run& r, v1::Run* p) {
  p->set_id(r.id);
  p->set_camera_id(r.camera_id);
  p->set_note(r.meta.note);
  p->set_source_file(r.meta.source_file);
  p->set_created_at_unix(r.created_at_unix);
  p->set_samples(r.samples);
  p->set_lux_min(r.lux_min);
  p->set_lux_max(r.lux_max);
  p->set_measured_z_min_mm(r.measured_z_min_mm);
  p->set_measured_z_max_mm(r.measured_z_max_mm);
}

void ToProto(const ModelVersion& m, const std::map<std::string, int64_t>& aliases,
             v1::ModelVersion* p) {
  for (const auto& [name, version] : aliases) {
    if (version == m.version) p->add_aliases(name);
  }
  AddNames(m.features, p->mutable_features());
  p->set_method(MethodName(m.method));
  for (const Candidate& c : m.candidates) {
    v1::Candidate* k = p->add_candidates();
    k->set_method(MethodName(c.method));
    for (double b : c.boundaries) k->add_boundaries_lux(b);
    AddNames(c.features, k->mutable_features());
    ToProto(c.in_sample, k->mutable_in_sample());
    ToProto(c.holdout, k->mutable_holdout());
    ToProto(c.nested, k->mutable_nested());
    k->set_chosen(c.chosen);
    k->set_served(c.served);
  }
  for (const MethodSummary& ms : m.methods) {
    v1::MethodSummary* k = p->add_methods();
    k->set_method(MethodName(ms.method));
    AddNames(ms.features, k->mutable_features());
    for (double b : ms.boundaries) k->add_boundaries_lux(b);
    ToProto(ms.nested, k->mutable_nested());
  }
  ToProto(m.lateral_x, p->mutable_lateral_x());
  ToProto(m.lateral_y, p->mutable_lateral_y());
  v1::IntervalCalibration* ic = p->mutable_interval();
  for (double r : m.interval.abs_residuals) ic->add_abs_residuals_mm(r);
  ic->set_count(static_cast<int64_t>(m.interval.count));
  ic->set_confidence(m.interval.confidence);
  ic->set_coverage(m.interval.coverage);
  if (m.origin) {
    v1::Origin* o = p->mutable_origin();
    o->set_camera_id(m.origin->camera_id);
    o->set_version(m.origin->version);
    o->set_server_build(m.origin->server_build);
    o->set_trained_at_unix(m.origin->trained_at_unix);
    o->set_imported_at_unix(m.origin->imported_at_unix);
  }
  p->set_camera_id(m.camera_id);
  p->set_version(m.version);
  p->set_trained_at_unix(m.trained_at_unix);
  for (int64_t id : m.run_ids) p->add_run_ids(id);
  for (double b : m.light_ranges.boundaries()) p->add_boundaries_lux(b);
  p->set_sample_count(static_cast<int64_t>(m.sample_count));
  for (const RangeModel& r : m.ranges) {
    v1::RangeModel* rp = p->add_ranges();
    rp->set_index(r.index);
    rp->set_lux_lo(r.lux_lo);
    rp->set_lux_hi(r.lux_hi);
    rp->set_samples(static_cast<int64_t>(r.samples));
    rp->set_skipped_reason(r.skipped_reason);
    if (r.fit) ToProto(*r.fit, rp->mutable_fit());
    if (r.x_fit) ToProto(*r.x_fit, rp->mutable_x_fit());
    if (r.y_fit) ToProto(*r.y_fit, rp->mutable_y_fit());
  }
  ToProto(m.simple, p->mutable_simple());
  ToProto(m.raw, p->mutable_raw());
  ToProto(m.ranged, p->mutable_ranged());
  v1::Holdout* h = p->mutable_holdout();
  h->set_scheme(m.holdout.scheme);
  h->set_folds(m.holdout.folds);
  ToProto(m.holdout.raw, h->mutable_raw());
  ToProto(m.holdout.simple, h->mutable_simple());
  ToProto(m.holdout.ranged, h->mutable_ranged());
  ToProto(m.holdout.nested, h->mutable_nested());
  p->set_server_build(m.server_build);
}

void ToProto(const PredictOutcome& o, const Measurement& measured, v1::Prediction* p) {
  const Correction& c = o.correction;
  p->set_x_mm(c.x_mm);
  p->set_y_mm(c.y_mm);
  p->set_z_mm(c.z_mm);
  ToProto(measured, p->mutable_measured());
  p->set_range(c.range);
  p->set_range_lux_lo(c.lux_lo);
  p->set_range_lux_hi(c.lux_hi);
  p->set_version(o.version);
  p->set_extrapolated(c.extrapolated);
  p->set_x_corrected(c.x_corrected);
  p->set_y_corrected(c.y_corrected);
  if (c.has_interval) {
    p->set_z_lo_mm(c.z_lo_mm);
    p->set_z_hi_mm(c.z_hi_mm);
    p->set_confidence(c.confidence);
  }
}

}  // namespace luxpose::server
