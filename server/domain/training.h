// Training: new model versions from a camera's runs, versions trained elsewhere taken
// in, and the report that shows how a version was made. Thread-safe.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "answers/answers.h"
#include "common/status.h"
#include "model/activation_rule.h"
#include "model/trainer.h"
#include "server/domain/cameras.h"
#include "server/domain/engine_observer.h"
#include "server/domain/version_manager.h"
#include "storage/store.h"

namespace luxpose::server {

// What a training may force: the method, the features, the reported confidence.
struct TrainChoice {
  std::optional<Method> method;
  std::optional<FeatureSet> features;
  double confidence = kDefaultConfidence;
  std::optional<ScaleKind> interval_scale;
};

// When a newly trained version becomes production. The camera's first always does.
enum class Activation {
  kNo,
  kYes,
  kIfBetter,  // when the activation rule says so (model/activation_rule.h)
};

// A version just trained and stored, and with Activation::kIfBetter the verdict.
struct Trained {
  ModelHandle model;
  std::optional<ActivationVerdict> verdict;
};

// At most this many of the camera's latest verifications go into a report.
inline constexpr size_t kMaxReportVerifications = 10'000;

class Training {
 public:
  // Every reference must outlive the Training; `server_build` is recorded in every
  // version trained here.
  Training(storage::Store& store, VersionManager& versions, Cameras& cameras,
           EngineObserver& observer, std::string server_build);

  // Trains and stores a new version, and loads it. It becomes production as `activate`
  // says, or when it is the camera's first. `boundaries` overrides the camera's.
  Result<Trained> Train(const std::string& camera_id, const std::vector<int64_t>& run_ids,
                        const std::optional<std::vector<double>>& boundaries,
                        Activation activate = Activation::kNo,
                        const std::function<bool()>& abandoned = nullptr,
                        const TrainChoice& choice = TrainChoice());
  // The version (0: production) with its training samples, retrained the same way to
  // recover every sample's predictions. FAILED_PRECONDITION for an imported version
  // (its samples are elsewhere) or when its runs are gone.
  Result<CalibrationReport> Report(const std::string& camera_id, int64_t version);
  // Stores a version trained elsewhere under the camera's next number, keeping where it
  // came from. INVALID_ARGUMENT when its ranges, coefficients or spans do not hold up.
  Result<ModelHandle> Import(const std::string& camera_id, ModelVersion model,
                             bool activate);
  // Where every alias of the matching cameras points now (for WatchModels).
  Result<std::vector<AliasMove>> CurrentAliases(const std::string& camera_id,
                                                const std::string& cell_id);

 private:
  // The activation rule's verdict on `model` (trained on `set` with `ranges` and
  // `choice`) against the camera's production version (activate when it has none).
  ActivationVerdict Judge(const std::string& camera_id, const Camera& camera,
                          const LightRanges& ranges, const TrainingSet& set,
                          const TrainChoice& choice, const ModelVersion& model);
  // The options of a training of `camera` with `ranges` and `choice`.
  static TrainOptions OptionsOf(const Camera& camera, const LightRanges& ranges,
                                const TrainChoice& choice);
  // The version trained on `set`, with its identity, checked; nothing stored yet.
  Result<ModelVersion> Fit(const std::string& camera_id, const Camera& camera,
                           const LightRanges& ranges, const TrainingSet& set,
                           const TrainChoice& choice);
  // The report's samples and trace: `m` retrained on its runs, which must still hold
  // what it was trained on.
  Status Retrace(const std::string& camera_id, const ModelVersion& m,
                 CalibrationReport& report);

  storage::Store& store_;
  VersionManager& versions_;
  Cameras& cameras_;
  EngineObserver& observer_;
  const std::string server_build_;
};

}  // namespace luxpose::server
