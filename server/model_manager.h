// ModelManager: the model versions a server has loaded, and which one each camera serves.
//
// A request pins the version it uses by holding a shared_ptr<const ModelVersion>, so a
// version can never change or vanish under it. Publishing a new version swaps an
// immutable snapshot atomically: readers (Predict) never take a lock; writers serialize
// among themselves.
#pragma once

#include <atomic>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <unordered_map>

#include "model/model_version.h"

namespace luxpose::server {

using ModelHandle = std::shared_ptr<const ModelVersion>;

class ModelManager {
 public:
  ModelManager();

  // The version the camera serves, or null when it has none (or is unknown).
  ModelHandle Serving(const std::string& camera_id) const;
  // A loaded version of the camera, or null when it is not loaded.
  ModelHandle Loaded(const std::string& camera_id, int64_t version) const;

  // Loads `model`; it becomes the serving version when `serve` and it is newer than the
  // one served now.
  void Publish(ModelHandle model, bool serve);
  // Unloads every version of the camera.
  void Forget(const std::string& camera_id);

 private:
  struct CameraModels {
    ModelHandle serving;
    std::map<int64_t, ModelHandle> loaded;
  };
  using Snapshot = std::unordered_map<std::string, std::shared_ptr<const CameraModels>>;

  std::shared_ptr<const CameraModels> Find(const std::string& camera_id) const;

  std::atomic<std::shared_ptr<const Snapshot>> snapshot_;
  std::mutex write_mu_;
};

}  // namespace luxpose::server
