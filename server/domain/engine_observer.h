// EngineObserver: what the Engine reports as it works, for metrics. The default does
// nothing. Called from request threads, concurrently: implementations must be
// thread-safe and cheap (the predict path calls OnPrediction).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "model/model_version.h"
#include "model/verification.h"

namespace luxpose::server {

class EngineObserver {
 public:
  virtual ~EngineObserver() = default;
  virtual void OnPrediction(const std::string& /*camera_id*/, int /*range*/) {}
  // A prediction refused, by its reason's label (model/refusal.h: outside_lux_span,
  // outside_depth_span, no_interval, ...), or no_marker for a frame without one.
  virtual void OnRejection(const std::string& /*reason*/) {}
  virtual void OnFrame(double /*detect_seconds*/, bool /*found*/) {}
  virtual void OnTraining(double /*seconds*/, bool /*ok*/) {}
  // A version is stored (trained or imported).
  virtual void OnVersion(const ModelVersion& /*model*/) {}
  virtual void OnVersionDeleted(const std::string& /*camera_id*/, int64_t /*version*/) {}
  // A stored version was found quarantined (once per version and process).
  virtual void OnQuarantined(const ModelVersion& /*model*/) {}
  // The camera's production alias now points at `model`.
  virtual void OnProduction(const ModelVersion& /*model*/) {}
  virtual void OnStoredCounts(int64_t /*runs*/, int64_t /*samples*/) {}
  virtual void OnCameraDeleted(const std::string& /*camera_id*/) {}
  // A verification is stored with every live version's answer; `nested_mae_mm[i]` is
  // what the version of answer i promised (its nested held-out MAE).
  virtual void OnVerification(const Verification& /*v*/,
                              const std::vector<double>& /*nested_mae_mm*/) {}
  // On PostgreSQL: this server's feed of other servers' model changes is listening
  // (true) or lost and reconnecting (false). Never called on SQLite.
  virtual void OnReplicaFeed(bool /*connected*/) {}
};

}  // namespace luxpose::server
