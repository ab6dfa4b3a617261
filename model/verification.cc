#include "model/verification.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace luxpose {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// A span that grows to hold every measurement added.
void Extend(Span& s, const Measurement& m, bool first) {
  if (first) {
    s.lux_min = s.lux_max = m.lux;
    s.z_min_mm = s.z_max_mm = m.z_mm;
    s.x_min_mm = s.x_max_mm = m.x_mm;
    s.y_min_mm = s.y_max_mm = m.y_mm;
    return;
  }
  s.lux_min = std::min(s.lux_min, m.lux), s.lux_max = std::max(s.lux_max, m.lux);
  s.z_min_mm = std::min(s.z_min_mm, m.z_mm), s.z_max_mm = std::max(s.z_max_mm, m.z_mm);
  s.x_min_mm = std::min(s.x_min_mm, m.x_mm), s.x_max_mm = std::max(s.x_max_mm, m.x_mm);
  s.y_min_mm = std::min(s.y_min_mm, m.y_mm), s.y_max_mm = std::max(s.y_max_mm, m.y_mm);
}

// The sums a version's drift is made of.
struct DriftSums {
  VersionDrift drift;
  double abs_error = 0;
  size_t covered = 0;
};

void Add(DriftSums& sums, const Verification& v, const VerifiedAnswer& a) {
  VersionDrift& d = sums.drift;
  Extend(d.verified, v.measured, d.verifications == 0);
  if (d.verifications == 0 || v.measured_at_us < d.first_at_us)
    d.first_at_us = v.measured_at_us;
  if (d.verifications == 0 || v.measured_at_us >= d.last_at_us) {
    d.last_at_us = v.measured_at_us;
    d.alias = a.alias;
  }
  ++d.verifications;
  if (!a.answered) return;
  ++d.answered;
  sums.abs_error += std::abs(a.z_mm - v.true_z_mm);
  if (a.has_interval) {
    ++d.with_interval;
    sums.covered += a.z_lo_mm <= v.true_z_mm && v.true_z_mm <= a.z_hi_mm;
  }
}

VersionDrift Finish(DriftSums& sums, const std::vector<Verification>& all,
                    const ModelVersion* model) {
  VersionDrift d = sums.drift;
  d.live_mae_mm =
      d.answered > 0 ? sums.abs_error / static_cast<double>(d.answered) : kNaN;
  d.live_coverage = d.with_interval > 0 ? static_cast<double>(sums.covered) /
                                              static_cast<double>(d.with_interval)
                                        : kNaN;
  d.nested_mae_mm = model ? model->holdout.nested.mae_mm : kNaN;
  d.live_to_nested = d.nested_mae_mm > 0 ? d.live_mae_mm / d.nested_mae_mm : kNaN;
  if (!model) return d;
  d.trained = model->simple.span;
  for (const Verification& v : all) {
    bool mine =
        std::any_of(v.answers.begin(), v.answers.end(),
                    [&](const VerifiedAnswer& a) { return a.version == d.version; });
    d.outside_lux += mine && (v.measured.lux < d.trained.lux_min ||
                              v.measured.lux > d.trained.lux_max);
  }
  return d;
}

}  // namespace

Status CheckVerification(const Verification& v) {
  LUXPOSE_RETURN_IF_ERROR(ValidateMeasurement(v.measured));
  // The truth obeys a calibration sample's limits: it may become one.
  Sample s;
  s.measured = v.measured;
  s.true_x_mm = v.true_x_mm.value_or(0);
  s.true_y_mm = v.true_y_mm.value_or(0);
  s.true_z_mm = v.true_z_mm;
  if (auto e = CheckSample(s)) return InvalidArgument(e->field + ": " + e->reason);
  if (v.measured_at_us < 0 || v.measured_at_us >= kMaxMeasuredAtUs) {
    return InvalidArgument(
        "timestamp_us is out of range; accepted: microseconds since the Unix epoch, "
        "before the year 10000, or 0 for now");
  }
  return Status::Ok();
}

std::vector<VersionDrift> DriftOf(
    const std::vector<Verification>& verifications,
    const std::map<int64_t, const ModelVersion*>& versions) {
  std::map<int64_t, DriftSums> by_version;
  for (const Verification& v : verifications) {
    for (size_t i = 0; i < v.answers.size(); ++i) {
      const VerifiedAnswer& a = v.answers[i];
      // Two aliases on one version: one answer of that version.
      if (std::any_of(v.answers.begin(), v.answers.begin() + static_cast<long>(i),
                      [&](const VerifiedAnswer& b) { return b.version == a.version; }))
        continue;
      DriftSums& sums = by_version[a.version];
      sums.drift.version = a.version;
      Add(sums, v, a);
    }
  }
  std::vector<VersionDrift> out;
  for (auto& [version, sums] : by_version) {
    auto it = versions.find(version);
    out.push_back(
        Finish(sums, verifications, it == versions.end() ? nullptr : it->second));
  }
  return out;
}

}  // namespace luxpose
