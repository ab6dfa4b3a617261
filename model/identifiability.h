// Identifiability: which features the calibration runs moved well beyond their noise,
// so that a fit can learn what each does. A rail run moves the marker along z only: its
// measured x and y vary with tracker noise (and with z, where the rail is not on the
// optical axis), so a coefficient fitted to them is noise that a marker a few mm off
// the rail turns into an error of a hundred millimetres. Such features are left out of
// every candidate (unless the training forces its features).
//
// Pure; safe from any thread.
#pragma once

#include <string>
#include <vector>

#include "model/features.h"
#include "model/sample.h"

namespace luxpose {

// What the runs did with one feature (x, y, z, lux), and whether a fit may use it.
struct FeatureSupport {
  std::string name;
  bool identifiable = false;
  // The true span (x, y, z: of the true position, mm; lux: of the measured lux) and
  // the scatter of the measured value among samples at one true position (the pooled
  // standard deviation; 0 when no position was measured twice).
  double span = 0;
  double scatter = 0;
  // "x left out: the runs moved it 0.0 mm (needed: 5 mm and 10x its scatter 0.21 mm)".
  std::string note;
};

struct IdentifiabilityRule {
  // x and y: the true span must reach this and 10 times the scatter.
  double min_lateral_span_mm = 5;
  double scatter_factor = 10;
  // lux: the measured span must reach this.
  double min_lux_span = 20;
};

// One entry per linear feature, in coefficient order (x, y, z, lux). z is always
// identifiable: the rail moves it, and z is what is corrected.
std::vector<FeatureSupport> JudgeFeatures(const std::vector<Sample>& samples,
                                          const IdentifiabilityRule& rule = {});

// `f` without the features `support` leaves out (z2 goes with z, which stays; lux·z
// goes with lux).
FeatureSet Restrict(FeatureSet f, const std::vector<FeatureSupport>& support);

// The distinct restrictions of FeatureSet::All(), fewest features first.
std::vector<FeatureSet> IdentifiableSets(const std::vector<FeatureSupport>& support);

}  // namespace luxpose
