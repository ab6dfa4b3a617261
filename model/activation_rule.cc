#include "model/activation_rule.h"

#include <cmath>
#include <cstdio>
#include <vector>

#include "model/correction.h"

namespace luxpose {
namespace {

// The lux values to try in [lo, hi]: both ends and either side of every boundary of
// `candidate` between them, where the candidate changes range model.
std::vector<double> LuxCorners(double lo, double hi, const ModelVersion& candidate) {
  std::vector<double> out = {lo, hi};
  for (double b : candidate.light_ranges.boundaries()) {
    if (b <= lo || b > hi) continue;
    out.push_back(std::nextafter(b, lo));
    out.push_back(b);
  }
  return out;
}

// Where in the image a range was tested, as x/z and y/z ends (0 when unknown: the axis).
std::pair<std::vector<double>, std::vector<double>> ImageCorners(const Span& s) {
  if (!s.ImageKnown()) return {{0}, {0}};
  return {{s.u_min, s.u_max}, {s.v_min, s.v_max}};
}

std::string Mm(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

}  // namespace

bool SameTraining(const TrainOptions& a, const TrainOptions& b) {
  return a.light_ranges.boundaries() == b.light_ranges.boundaries() &&
         a.method == b.method && a.features == b.features &&
         a.interval_scale == b.interval_scale && a.confidence == b.confidence &&
         a.min_samples_per_range == b.min_samples_per_range;
}

std::optional<Uncovered> FirstUncovered(const ModelVersion& candidate,
                                        const ModelVersion& production) {
  for (const RangeModel& r : production.ranges) {
    if (!r.fit) continue;
    auto [us, vs] = ImageCorners(r.fit->span);
    for (double lux : LuxCorners(r.AnswersLuxFrom(), r.AnswersLuxTo(), candidate)) {
      for (double z : {r.AnswersZFrom(), r.AnswersZTo()}) {
        for (double u : us) {
          for (double v : vs) {
            Measurement m{u * z, v * z, z, lux};
            if (!Correct(production, m, false).ok()) continue;
            auto mine = Correct(candidate, m, false);
            if (!mine.ok()) return Uncovered{m, mine.status()};
          }
        }
      }
    }
  }
  return std::nullopt;
}

ActivationVerdict JudgeActivation(const ModelVersion& candidate,
                                  const ModelVersion& production,
                                  double production_mae_mm) {
  const std::string theirs =
      "production (version " + std::to_string(production.version) + ")";
  if (!production.quarantined.empty())
    return {true, theirs + " is quarantined and serves nothing"};
  const double mine = candidate.holdout.nested.mae_mm;
  const std::string figures = "nested MAE " + Mm(mine) + " mm against " +
                              Mm(production_mae_mm) + " mm for " + theirs +
                              "'s training on the same samples";
  // Trainings that make the same choices in another order differ in the last bits.
  if (!std::isfinite(mine) || !(mine <= production_mae_mm + kSameMaeMm))
    return {false, figures + ": worse, not activated"};
  if (auto u = FirstUncovered(candidate, production)) {
    const Measurement& m = u->measurement;
    return {false, figures + ", but it refuses what " + theirs + " answers (lux " +
                       Mm(m.lux) + ", z " + Mm(m.z_mm) + " mm, x/z " +
                       Mm(m.x_mm / m.z_mm) + ", y/z " + Mm(m.y_mm / m.z_mm) + ": " +
                       u->refusal.reason() + "): not activated"};
  }
  return {true, figures + ", and it answers all that " + theirs + " answers"};
}

}  // namespace luxpose
