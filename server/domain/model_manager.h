// ModelManager: the model versions a server has loaded, and where each camera's aliases
// (production, staging, ...) point.
//
// A request pins the version it uses by holding a shared_ptr<const ModelVersion>, so a
// version can never change or vanish under it. Every change publishes a new immutable
// snapshot atomically: readers (Predict) never take a lock; writers serialize among
// themselves. An alias may only point at a loaded version, so a version is always
// loaded before an alias moves to it, and no request ever finds no model.
#pragma once

#include <atomic>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <unordered_map>

#include "common/status.h"
#include "model/model_version.h"

namespace luxpose::server {

class ModelManager {
 public:
  ModelManager();

  // The version an alias of the camera points at, or null.
  ModelHandle Aliased(const std::string& camera_id, const std::string& alias) const;
  // A loaded version of the camera, or null when it is not loaded.
  ModelHandle Loaded(const std::string& camera_id, int64_t version) const;
  // Every alias of the camera and its version.
  std::map<std::string, int64_t> Aliases(const std::string& camera_id) const;
  // Every alias of the camera and its model, from one snapshot.
  std::map<std::string, ModelHandle> AliasedModels(const std::string& camera_id) const;

  void Load(ModelHandle model);
  // FAILED_PRECONDITION unless the version is loaded.
  Status SetAlias(const std::string& camera_id, const std::string& alias,
                  int64_t version);
  // Unloads a version no alias points at.
  void Unload(const std::string& camera_id, int64_t version);
  // Unloads every version of the camera and drops its aliases.
  void Forget(const std::string& camera_id);

 private:
  struct CameraModels {
    std::map<int64_t, ModelHandle> loaded;
    std::map<std::string, ModelHandle> aliases;
  };
  using Snapshot = std::unordered_map<std::string, std::shared_ptr<const CameraModels>>;

  std::shared_ptr<const CameraModels> Find(const std::string& camera_id) const;
  // Applies `change` to a copy of the camera's models and publishes the result.
  template <typename Change>
  auto Update(const std::string& camera_id, Change&& change);

  std::atomic<std::shared_ptr<const Snapshot>> snapshot_;
  std::mutex write_mu_;
};

}  // namespace luxpose::server
