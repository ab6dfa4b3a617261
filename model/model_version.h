// A model version: the per-light-range corrections of one camera from one training,
// with the simple-regression baseline and the figures that judge them.
//
// Immutable once built: the server shares it between request threads behind a
// shared_ptr<const ModelVersion>.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "model/light_ranges.h"
#include "model/regression.h"

namespace luxpose {

struct RangeModel {
  int index = 0;
  double lux_lo = 0;
  double lux_hi = 0;
  // Samples of the training set that fall into the range.
  size_t samples = 0;
  // Set when the range could not be fitted, with the reason; `fit` is then empty.
  std::string skipped_reason;
  std::optional<LinearFit> fit;
};

// Cross-validated figures: each stop predicted by models fitted without it.
struct Holdout {
  std::string scheme;
  int folds = 0;
  Figures raw;
  Figures simple;
  // Over the held-out samples whose range could be refitted without them.
  Figures ranged;
};

// Where an imported version was trained.
struct Origin {
  std::string camera_id;
  int64_t version = 0;
  std::string server_build;
  int64_t trained_at_unix = 0;
  int64_t imported_at_unix = 0;
};

struct ModelVersion {
  // Identity and provenance, set by whoever stores the version.
  std::string camera_id;
  int64_t version = 0;
  int64_t trained_at_unix = 0;
  std::vector<int64_t> run_ids;
  std::string server_build;
  // Set for a version imported from another server.
  std::optional<Origin> origin;

  LightRanges light_ranges;
  size_t sample_count = 0;
  std::vector<RangeModel> ranges;
  LinearFit simple;
  // In-sample figures of the raw tracker over all samples.
  Figures raw;
  // In-sample figures of the per-range correction over the samples of fitted ranges.
  Figures ranged;
  Holdout holdout;
};

}  // namespace luxpose
