// The activation rule: whether a newly trained version may replace production on its
// own, without an operator comparing the two.
//
// It may when it is no worse where it counts and answers everywhere production does:
// its nested held-out MAE is no worse than that of production's training (what it
// forced, model/retrain.h) nested on the same samples, and every corner of what
// production was tested on (light, depth, where in the image, per fitted range) it
// answers too. Otherwise the operator decides (models activate).
//
// Pure; safe from any thread.
#pragma once

#include <optional>
#include <string>

#include "common/status.h"
#include "model/model_version.h"
#include "model/sample.h"
#include "model/trainer.h"

namespace luxpose {

// Nested MAEs closer than this (mm) are the same figure.
inline constexpr double kSameMaeMm = 1e-6;

struct ActivationVerdict {
  bool activate = false;
  // Why (either way), in words: "nested MAE 2.41 mm against 2.56 mm for production
  // (version 3)'s training on the same samples, and it answers all that ...".
  std::string why;
};

// Whether two trainings make the same choices: the same fixed ranges, and the same
// method, features, interval scale and confidence forced (or not).
bool SameTraining(const TrainOptions& a, const TrainOptions& b);

// A measurement that `production` answers and `candidate` refuses, among the corners
// of production's tested spans, with the candidate's refusal; none when the candidate
// answers them all.
struct Uncovered {
  Measurement measurement;
  Status refusal;
};
std::optional<Uncovered> FirstUncovered(const ModelVersion& candidate,
                                        const ModelVersion& production);

// The verdict on `candidate` against `production`, given the nested MAE (mm) of
// production's training on the candidate's samples.
ActivationVerdict JudgeActivation(const ModelVersion& candidate,
                                  const ModelVersion& production,
                                  double production_mae_mm);

}  // namespace luxpose
