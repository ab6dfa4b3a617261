#include "wire/interval.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "wire/enums.h"

namespace luxpose::wire {
namespace {

void ToProto(const CoverageGroup& g, v1::CoverageGroup* p) {
  p->set_label(g.label);
  p->set_lo(g.lo);
  p->set_hi(g.hi);
  p->set_count(static_cast<int64_t>(g.count));
  p->set_coverage(g.coverage);
  p->set_mean_half_width_mm(g.mean_half_width_mm);
}

CoverageGroup FromProto(const v1::CoverageGroup& p) {
  return {p.label(),    p.lo(),
          p.hi(),       static_cast<size_t>(std::max<int64_t>(0, p.count())),
          p.coverage(), p.mean_half_width_mm()};
}

template <typename Groups>
std::vector<CoverageGroup> GroupsOf(const Groups& groups) {
  std::vector<CoverageGroup> out;
  for (const auto& g : groups) out.push_back(FromProto(g));
  return out;
}

void ToProto(const IntervalScale& s, v1::IntervalScale* p) {
  p->set_kind(ScaleKindName(s.kind));
  p->set_scale_kind(IntervalScaleKindOf(s.kind));
  p->set_intercept(s.intercept);
  p->set_slope(s.slope);
  p->set_floor(s.floor);
}

// Absent (a version from before) or unknown: constant.
IntervalScale FromProto(const v1::IntervalScale& p) {
  auto kind = ParseScaleKind(p.kind());
  if (!kind) return IntervalScale();
  return {*kind, p.intercept(), p.slope(), p.floor()};
}

void ToProto(const ScaleCandidate& c, v1::ScaleCandidate* p) {
  p->set_kind(ScaleKindName(c.kind));
  p->set_scale_kind(IntervalScaleKindOf(c.kind));
  p->set_coverage(c.coverage);
  p->set_mean_half_width_mm(c.mean_half_width_mm);
  p->set_mean_interval_score_mm(c.mean_interval_score_mm);
  for (const CoverageGroup& g : c.by_depth) ToProto(g, p->add_coverage_by_depth());
  p->set_valid(c.valid);
  p->set_chosen(c.chosen);
}

ScaleCandidate FromProto(const v1::ScaleCandidate& p) {
  ScaleCandidate c;
  c.kind = ParseScaleKind(p.kind()).value_or(ScaleKind::kConstant);
  c.coverage = p.coverage();
  c.mean_half_width_mm = p.mean_half_width_mm();
  c.mean_interval_score_mm = p.mean_interval_score_mm();
  c.by_depth = GroupsOf(p.coverage_by_depth());
  c.valid = p.valid();
  c.chosen = p.chosen();
  return c;
}

Status CheckCoverageGroups(const std::vector<CoverageGroup>& groups,
                           const std::string& field) {
  bool ok = groups.size() <= IntervalCalibration::kMaxGroups;
  for (const CoverageGroup& g : groups) {
    ok = ok && g.label.size() <= 64 && g.coverage >= 0 && g.coverage <= 1 &&
         std::isfinite(g.lo) && !std::isnan(g.hi) && g.mean_half_width_mm >= 0;
  }
  if (ok) return Status::Ok();
  return InvalidArgument(field + " must hold at most " +
                         std::to_string(IntervalCalibration::kMaxGroups) +
                         " groups, each with a label of at most 64 characters, coverage "
                         "in [0, 1] and a finite lo");
}

Status CheckStoredResiduals(const IntervalCalibration& cal, const std::string& field) {
  if (std::is_sorted(cal.abs_residuals.begin(), cal.abs_residuals.end()) &&
      cal.abs_residuals.size() <= IntervalCalibration::kMaxStored &&
      cal.abs_residuals.size() <= cal.count &&
      (cal.count == 0 || !cal.abs_residuals.empty()) &&
      (cal.abs_residuals.empty() || cal.abs_residuals.front() >= 0))
    return Status::Ok();
  return InvalidArgument(
      field + ".abs_residuals_mm must be sorted ascending, at least 0, at most " +
      std::to_string(IntervalCalibration::kMaxStored) + " and at most " + field +
      ".count (" + std::to_string(cal.count) + ") values, and not empty when count > 0");
}

Status CheckScale(const v1::IntervalCalibration& p, const std::string& field) {
  if (!p.has_scale()) return Status::Ok();
  if (!ParseScaleKind(p.scale().kind())) {
    return InvalidArgument(field +
                           ".scale.kind must be one of constant, z, z2, lux (got " +
                           std::to_string(p.scale().kind().size()) + " characters)");
  }
  if (!FromProto(p.scale()).Valid() || !(p.score_rms_mm() >= 0) ||
      !std::isfinite(p.score_rms_mm())) {
    return InvalidArgument(field +
                           ".scale must have a finite intercept and slope and a floor "
                           "above 0 (a constant scale: an intercept above 0), and "
                           "score_rms_mm must be finite and at least 0");
  }
  return Status::Ok();
}

}  // namespace

void ToProto(const IntervalCalibration& cal, v1::IntervalCalibration* ic) {
  for (double r : cal.abs_residuals) ic->add_abs_residuals_mm(r);
  ic->set_count(static_cast<int64_t>(cal.count));
  ic->set_confidence(cal.confidence);
  ic->set_coverage(cal.coverage);
  for (const CoverageGroup& g : cal.by_depth) ToProto(g, ic->add_coverage_by_depth());
  for (const CoverageGroup& g : cal.by_range) ToProto(g, ic->add_coverage_by_range());
  ToProto(cal.scale, ic->mutable_scale());
  ic->set_score_rms_mm(cal.score_rms);
  for (const ScaleCandidate& c : cal.scale_candidates)
    ToProto(c, ic->add_scale_candidates());
  ic->set_required_coverage(cal.required_coverage);
  ic->set_stops(static_cast<int64_t>(cal.stops));
}

IntervalCalibration FromProto(const v1::IntervalCalibration& ic) {
  IntervalCalibration cal;
  cal.abs_residuals.assign(ic.abs_residuals_mm().begin(), ic.abs_residuals_mm().end());
  cal.count = static_cast<size_t>(std::max<int64_t>(0, ic.count()));
  cal.confidence = ic.confidence();
  cal.coverage = ic.coverage();
  cal.by_depth = GroupsOf(ic.coverage_by_depth());
  cal.by_range = GroupsOf(ic.coverage_by_range());
  cal.scale = FromProto(ic.scale());
  cal.score_rms = ic.score_rms_mm();
  for (const auto& c : ic.scale_candidates())
    cal.scale_candidates.push_back(FromProto(c));
  cal.required_coverage = ic.required_coverage();
  cal.stops = static_cast<size_t>(std::max<int64_t>(0, ic.stops()));
  return cal;
}

Status CheckInterval(const v1::IntervalCalibration& p, const char* field) {
  const std::string f = field;
  const IntervalCalibration cal = FromProto(p);
  LUXPOSE_RETURN_IF_ERROR(CheckCoverageGroups(cal.by_depth, f + ".coverage_by_depth"));
  LUXPOSE_RETURN_IF_ERROR(CheckCoverageGroups(cal.by_range, f + ".coverage_by_range"));
  if (p.scale_candidates_size() > static_cast<int>(std::size(kScaleKinds)))
    return InvalidArgument(f + ".scale_candidates must hold at most " +
                           std::to_string(std::size(kScaleKinds)) + " candidates");
  for (const ScaleCandidate& c : cal.scale_candidates)
    LUXPOSE_RETURN_IF_ERROR(
        CheckCoverageGroups(c.by_depth, f + ".scale_candidates.coverage_by_depth"));
  LUXPOSE_RETURN_IF_ERROR(CheckScale(p, f));
  return CheckStoredResiduals(cal, f);
}

}  // namespace luxpose::wire
