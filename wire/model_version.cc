#include "wire/model_version.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "model/interval.h"
#include "model/version_checks.h"
#include "wire/enums.h"
#include "wire/interval.h"

namespace luxpose::wire {
namespace {

// The interval conversions of wire/interval.h, beside this file's own overloads.
using ::luxpose::wire::FromProto;
using ::luxpose::wire::ToProto;

constexpr size_t kMaxReason = 512;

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
  if (f.span.LateralKnown()) {
    p->set_measured_x_min_mm(f.span.x_min_mm);
    p->set_measured_x_max_mm(f.span.x_max_mm);
    p->set_measured_y_min_mm(f.span.y_min_mm);
    p->set_measured_y_max_mm(f.span.y_max_mm);
  }
  if (f.span.ImageKnown()) {
    p->set_image_x_min(f.span.u_min);
    p->set_image_x_max(f.span.u_max);
    p->set_image_y_min(f.span.v_min);
    p->set_image_y_max(f.span.v_max);
  }
}

void ToProto(const EdgeCheck& e, v1::EdgeCheck* p) {
  p->set_held_out(static_cast<int64_t>(e.held_out));
  p->set_covered(static_cast<int64_t>(e.covered));
  p->set_tested(e.tested);
  p->set_passed(e.passed);
  p->set_reach(e.reach);
}

void ToProto(const Lateral& l, v1::Lateral* p) {
  p->set_corrected(l.corrected);
  p->set_note(l.note);
  ToProto(l.in_sample, p->mutable_in_sample());
  ToProto(l.holdout, p->mutable_holdout());
  if (l.corrected) ToProto(l.interval, p->mutable_interval());
}

template <typename Repeated>
void AddNames(const FeatureSet& f, Repeated* out) {
  for (const std::string& n : f.Names()) out->Add(std::string(n));
}

void ToProto(const Candidate& c, v1::Candidate* k) {
  k->set_method(MethodName(c.method));
  k->set_method_kind(TrainingMethodOf(c.method));
  for (double b : c.boundaries) k->add_boundaries_lux(b);
  AddNames(c.features, k->mutable_features());
  ToProto(c.in_sample, k->mutable_in_sample());
  ToProto(c.holdout, k->mutable_holdout());
  ToProto(c.nested, k->mutable_nested());
  k->set_chosen(c.chosen);
  k->set_served(c.served);
  k->set_stops(static_cast<int64_t>(c.stops));
  k->set_shrink(c.shrink);
}

void ToProto(const MethodSummary& ms, v1::MethodSummary* k) {
  k->set_method(MethodName(ms.method));
  k->set_method_kind(TrainingMethodOf(ms.method));
  AddNames(ms.features, k->mutable_features());
  for (double b : ms.boundaries) k->add_boundaries_lux(b);
  ToProto(ms.nested, k->mutable_nested());
  k->set_stops(static_cast<int64_t>(ms.stops));
  k->set_not_compared(ms.not_compared);
}

void ToProto(const Origin& origin, v1::Origin* o) {
  o->set_camera_id(origin.camera_id);
  o->set_version(origin.version);
  o->set_server_build(origin.server_build);
  o->set_trained_at_unix(origin.trained_at_unix);
  o->set_imported_at_unix(origin.imported_at_unix);
}

void ToProto(const RangeModel& r, v1::RangeModel* rp) {
  rp->set_index(r.index);
  rp->set_lux_lo(r.lux_lo);
  rp->set_lux_hi(r.lux_hi);
  rp->set_samples(static_cast<int64_t>(r.samples));
  rp->set_skipped_reason(r.skipped_reason);
  rp->set_fallback(r.fallback);
  if (r.fit) ToProto(*r.fit, rp->mutable_fit());
  if (r.x_fit) ToProto(*r.x_fit, rp->mutable_x_fit());
  if (r.y_fit) ToProto(*r.y_fit, rp->mutable_y_fit());
  if (r.lux_edges.checked) {
    ToProto(r.lux_edges.low, rp->mutable_lux_low());
    ToProto(r.lux_edges.high, rp->mutable_lux_high());
  }
  if (r.z_edges.checked) {
    ToProto(r.z_edges.low, rp->mutable_z_near());
    ToProto(r.z_edges.high, rp->mutable_z_far());
  }
}

void ToProto(const Holdout& holdout, v1::Holdout* h) {
  h->set_scheme(holdout.scheme);
  h->set_scheme_kind(HoldoutSchemeOf(holdout.scheme));
  h->set_folds(holdout.folds);
  ToProto(holdout.raw, h->mutable_raw());
  ToProto(holdout.simple, h->mutable_simple());
  ToProto(holdout.ranged, h->mutable_ranged());
  ToProto(holdout.nested, h->mutable_nested());
}

// What the training chose and judged: features, method, candidates, lateral fits and
// the interval calibration.
void ChoiceToProto(const ModelVersion& m, v1::ModelVersion* p) {
  AddNames(m.features, p->mutable_features());
  p->set_method(MethodName(m.method));
  p->set_method_kind(TrainingMethodOf(m.method));
  for (const Candidate& c : m.candidates) ToProto(c, p->add_candidates());
  for (const MethodSummary& ms : m.methods) ToProto(ms, p->add_methods());
  ToProto(m.lateral_x, p->mutable_lateral_x());
  ToProto(m.lateral_y, p->mutable_lateral_y());
  ToProto(m.interval, p->mutable_interval());
}

}  // namespace

void ToProto(const ModelVersion& m, const std::map<std::string, int64_t>& aliases,
             v1::ModelVersion* p) {
  for (const auto& [name, version] : aliases) {
    if (version == m.version) p->add_aliases(name);
  }
  ChoiceToProto(m, p);
  if (m.origin) ToProto(*m.origin, p->mutable_origin());
  p->set_camera_id(m.camera_id);
  p->set_version(m.version);
  p->set_trained_at_unix(m.trained_at_unix);
  for (int64_t id : m.run_ids) p->add_run_ids(id);
  for (double b : m.light_ranges.boundaries()) p->add_boundaries_lux(b);
  p->set_sample_count(static_cast<int64_t>(m.sample_count));
  for (const RangeModel& r : m.ranges) ToProto(r, p->add_ranges());
  ToProto(m.simple, p->mutable_simple());
  ToProto(m.raw, p->mutable_raw());
  ToProto(m.ranged, p->mutable_ranged());
  ToProto(m.holdout, p->mutable_holdout());
  p->set_server_build(m.server_build);
  p->set_quarantined(m.quarantined);
  for (const FeatureSupport& f : m.feature_support) {
    v1::FeatureSupport* q = p->add_feature_support();
    q->set_name(f.name);
    q->set_identifiable(f.identifiable);
    q->set_span(f.span);
    q->set_scatter(f.scatter);
    q->set_note(f.note);
  }
  for (const std::string& w : m.warnings) p->add_warnings(w);
}

namespace {

Figures FromProto(const v1::Figures& p) {
  return {static_cast<size_t>(p.samples()), p.r2(), p.mae_mm(), p.rmse_mm(),
          p.reduction_pct()};
}

LinearFit FromProto(const v1::Fit& p) {
  LinearFit f;
  f.coef = {p.coef().intercept(), p.coef().x(),  p.coef().y(),    p.coef().z(),
            p.coef().lux(),       p.coef().z2(), p.coef().lux_z()};
  f.dropped_features.assign(p.dropped_features().begin(), p.dropped_features().end());
  f.span = {p.lux_min(), p.lux_max(), p.measured_z_min_mm(), p.measured_z_max_mm()};
  if (p.has_measured_x_min_mm() || p.has_measured_x_max_mm() ||
      p.has_measured_y_min_mm() || p.has_measured_y_max_mm()) {
    // A missing end reads as NaN, which ValidateImported refuses.
    const double nan = std::numeric_limits<double>::quiet_NaN();
    f.span.x_min_mm = p.has_measured_x_min_mm() ? p.measured_x_min_mm() : nan;
    f.span.x_max_mm = p.has_measured_x_max_mm() ? p.measured_x_max_mm() : nan;
    f.span.y_min_mm = p.has_measured_y_min_mm() ? p.measured_y_min_mm() : nan;
    f.span.y_max_mm = p.has_measured_y_max_mm() ? p.measured_y_max_mm() : nan;
  }
  if (p.has_image_x_min() || p.has_image_x_max() || p.has_image_y_min() ||
      p.has_image_y_max()) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    f.span.u_min = p.has_image_x_min() ? p.image_x_min() : nan;
    f.span.u_max = p.has_image_x_max() ? p.image_x_max() : nan;
    f.span.v_min = p.has_image_y_min() ? p.image_y_min() : nan;
    f.span.v_max = p.has_image_y_max() ? p.image_y_max() : nan;
  }
  f.figures = FromProto(p.figures());
  return f;
}

Lateral FromProto(const v1::Lateral& p) {
  return {p.corrected(), p.note(), FromProto(p.in_sample()), FromProto(p.holdout()),
          FromProto(p.interval())};
}

Result<FeatureSet> FeaturesFromProto(
    const google::protobuf::RepeatedPtrField<std::string>& f) {
  if (f.empty()) return FeatureSet();  // versions from before feature sets
  return FeatureSet::FromNames({f.begin(), f.end()});
}

// A negative count reads as one no range can hold, which CheckVersion refuses.
size_t CountOf(int64_t n) { return n < 0 ? std::numeric_limits<size_t>::max() : n; }

EdgeCheck FromProto(const v1::EdgeCheck& p) {
  return {CountOf(p.held_out()), CountOf(p.covered()), p.tested(), p.passed(), p.reach()};
}

RangeModel FromProto(const v1::RangeModel& r) {
  RangeModel rm;
  rm.samples = static_cast<size_t>(r.samples());
  rm.skipped_reason = r.skipped_reason();
  rm.fallback = r.fallback() && r.has_fit();
  if (r.has_fit()) rm.fit = FromProto(r.fit());
  if (r.has_x_fit()) rm.x_fit = FromProto(r.x_fit());
  if (r.has_y_fit()) rm.y_fit = FromProto(r.y_fit());
  if (r.has_lux_low() || r.has_lux_high())
    rm.lux_edges = {true, FromProto(r.lux_low()), FromProto(r.lux_high())};
  if (r.has_z_near() || r.has_z_far())
    rm.z_edges = {true, FromProto(r.z_near()), FromProto(r.z_far())};
  return rm;
}

Holdout FromProto(const v1::Holdout& p) {
  Holdout h;
  h.scheme = p.scheme();
  h.folds = p.folds();
  h.raw = FromProto(p.raw());
  h.simple = FromProto(p.simple());
  h.ranged = FromProto(p.ranged());
  h.nested = FromProto(p.nested());
  return h;
}

Origin FromProto(const v1::Origin& p) {
  return Origin{p.camera_id(), p.version(), p.server_build(), p.trained_at_unix(),
                p.imported_at_unix()};
}

// The method, features and boundaries that name a candidate or a method summary.
template <typename Message, typename Named>
Status NameFromProto(const Message& p, Named& k) {
  LUXPOSE_ASSIGN_OR_RETURN(k.method, ParseMethod(p.method()));
  LUXPOSE_ASSIGN_OR_RETURN(k.features, FeaturesFromProto(p.features()));
  k.boundaries.assign(p.boundaries_lux().begin(), p.boundaries_lux().end());
  return Status::Ok();
}

Result<Candidate> FromProto(const v1::Candidate& c) {
  Candidate k;
  LUXPOSE_RETURN_IF_ERROR(NameFromProto(c, k));
  k.in_sample = FromProto(c.in_sample());
  k.holdout = FromProto(c.holdout());
  k.nested = FromProto(c.nested());
  k.chosen = c.chosen();
  k.served = c.served();
  k.stops = static_cast<size_t>(std::max<int64_t>(0, c.stops()));
  if (!(c.shrink() >= 0) || !std::isfinite(c.shrink()))
    return InvalidArgument("candidates.shrink must be finite and at least 0");
  k.shrink = c.shrink();
  return k;
}

Result<MethodSummary> FromProto(const v1::MethodSummary& ms) {
  MethodSummary k;
  LUXPOSE_RETURN_IF_ERROR(NameFromProto(ms, k));
  k.nested = FromProto(ms.nested());
  k.stops = static_cast<size_t>(std::max<int64_t>(0, ms.stops()));
  if (ms.not_compared().size() > kMaxReason)
    return InvalidArgument("methods.not_compared must be at most " +
                           std::to_string(kMaxReason) + " characters");
  k.not_compared = ms.not_compared();
  return k;
}

// The method, features, candidates and method summaries of `p` into `m`.
Status ChoiceFromProto(const v1::ModelVersion& p, ModelVersion& m) {
  if (!p.method().empty()) {
    LUXPOSE_ASSIGN_OR_RETURN(auto method, ParseMethod(p.method()));
    m.method = method;
  }
  LUXPOSE_ASSIGN_OR_RETURN(auto features, FeaturesFromProto(p.features()));
  m.features = features;
  for (const v1::Candidate& c : p.candidates()) {
    LUXPOSE_ASSIGN_OR_RETURN(auto k, FromProto(c));
    m.candidates.push_back(std::move(k));
  }
  for (const v1::MethodSummary& ms : p.methods()) {
    LUXPOSE_ASSIGN_OR_RETURN(auto k, FromProto(ms));
    m.methods.push_back(std::move(k));
  }
  return Status::Ok();
}

// The counts of `p` within VersionLimits, before anything is converted: an oversized
// import costs no more than its parse. The rest is CheckVersion's, after conversion.
Status CheckCounts(const v1::ModelVersion& p) {
  using L = VersionLimits;
  const std::pair<const char*, size_t> counts[] = {
      {"candidates", L::kMaxCandidates},
      {"methods", L::kMaxMethods},
      {"run_ids", L::kMaxRunIds},
      {"ranges", LightRanges::kMaxBoundaries + 1},
      {"feature_support", L::kMaxFeatureSupport},
      {"warnings", L::kMaxWarnings}};
  const int sizes[] = {p.candidates_size(), p.methods_size(),         p.run_ids_size(),
                       p.ranges_size(),     p.feature_support_size(), p.warnings_size()};
  for (size_t i = 0; i < std::size(sizes); ++i) {
    if (static_cast<size_t>(sizes[i]) > counts[i].second) {
      return InvalidArgument(std::string("model.") + counts[i].first + " holds " +
                             std::to_string(sizes[i]) + " entries; accepted: at most " +
                             std::to_string(counts[i].second));
    }
  }
  if (!p.quarantined().empty())
    return InvalidArgument(
        "model is quarantined (see its 'quarantined'); import a sound one");
  return Status::Ok();
}

}  // namespace

Result<ModelVersion> FromProto(const v1::ModelVersion& p) {
  LUXPOSE_RETURN_IF_ERROR(CheckCounts(p));
  LUXPOSE_ASSIGN_OR_RETURN(auto ranges, LightRanges::Make({p.boundaries_lux().begin(),
                                                           p.boundaries_lux().end()}));
  ModelVersion m;
  m.camera_id = p.camera_id();
  m.version = p.version();
  m.trained_at_unix = p.trained_at_unix();
  m.run_ids.assign(p.run_ids().begin(), p.run_ids().end());
  m.server_build = p.server_build();
  if (p.has_origin()) m.origin = FromProto(p.origin());
  m.light_ranges = ranges;
  m.sample_count = static_cast<size_t>(p.sample_count());
  // A range's index and bounds follow from its place and the boundaries.
  for (int k = 0; k < p.ranges_size(); ++k) {
    RangeModel r = FromProto(p.ranges(k));
    r.index = k;
    if (static_cast<size_t>(k) < ranges.count())
      r.lux_lo = ranges.lo(k), r.lux_hi = ranges.hi(k);
    m.ranges.push_back(std::move(r));
  }
  m.simple = FromProto(p.simple());
  m.raw = FromProto(p.raw());
  m.ranged = FromProto(p.ranged());
  m.holdout = FromProto(p.holdout());
  LUXPOSE_RETURN_IF_ERROR(ChoiceFromProto(p, m));
  m.lateral_x = FromProto(p.lateral_x());
  m.lateral_y = FromProto(p.lateral_y());
  LUXPOSE_RETURN_IF_ERROR(CheckInterval(p.interval(), "interval"));
  LUXPOSE_RETURN_IF_ERROR(CheckInterval(p.lateral_x().interval(), "lateral_x.interval"));
  LUXPOSE_RETURN_IF_ERROR(CheckInterval(p.lateral_y().interval(), "lateral_y.interval"));
  m.interval = FromProto(p.interval());
  for (const v1::FeatureSupport& f : p.feature_support())
    m.feature_support.push_back(
        {f.name(), f.identifiable(), f.span(), f.scatter(), f.note()});
  m.warnings.assign(p.warnings().begin(), p.warnings().end());
  return m;
}

void ToProto(const Sample& s, const TrainingTrace& t, size_t i,
             const IntervalCalibration& cal, double confidence, v1::ReportSample* r) {
  if (s.stop) r->set_stop(*s.stop);
  r->set_lux(s.measured.lux);
  r->set_true_z_mm(s.true_z_mm);
  r->set_raw_z_mm(s.measured.z_mm);
  r->set_raw_x_mm(s.measured.x_mm);
  r->set_raw_y_mm(s.measured.y_mm);
  r->set_simple_z_mm(t.simple_z[i]);
  r->set_simple_holdout_z_mm(t.simple_holdout_z[i]);
  r->set_ranged_z_mm(t.ranged_z[i]);
  r->set_ranged_holdout_z_mm(t.ranged_holdout_z[i]);
  r->set_ranged_range(t.ranged_range[i]);
  r->set_served_holdout_z_mm(t.served_holdout_z[i]);
  r->set_served_range(t.served_range[i]);
  const double z = t.served_holdout_z[i];
  const double half = HalfWidthAt(cal, confidence, z, s.measured.lux);
  r->set_z_lo_mm(z - half);
  r->set_z_hi_mm(z + half);
}

}  // namespace luxpose::wire
