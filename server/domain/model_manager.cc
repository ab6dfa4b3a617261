#include "server/domain/model_manager.h"

namespace luxpose::server {

ModelManager::ModelManager() : snapshot_(std::make_shared<const Snapshot>()) {}

std::shared_ptr<const ModelManager::CameraModels> ModelManager::Find(
    const std::string& camera_id) const {
  std::shared_ptr<const Snapshot> snap = snapshot_.load(std::memory_order_acquire);
  auto it = snap->find(camera_id);
  return it == snap->end() ? nullptr : it->second;
}

ModelHandle ModelManager::Aliased(const std::string& camera_id,
                                  const std::string& alias) const {
  auto models = Find(camera_id);
  if (!models) return nullptr;
  auto it = models->aliases.find(alias);
  return it == models->aliases.end() ? nullptr : it->second;
}

ModelHandle ModelManager::Loaded(const std::string& camera_id, int64_t version) const {
  auto models = Find(camera_id);
  if (!models) return nullptr;
  auto it = models->loaded.find(version);
  return it == models->loaded.end() ? nullptr : it->second;
}

std::map<std::string, int64_t> ModelManager::Aliases(const std::string& camera_id) const {
  std::map<std::string, int64_t> out;
  if (auto models = Find(camera_id)) {
    for (const auto& [name, model] : models->aliases) out[name] = model->version;
  }
  return out;
}

std::map<std::string, ModelHandle> ModelManager::AliasedModels(
    const std::string& camera_id) const {
  auto models = Find(camera_id);
  return models ? models->aliases : std::map<std::string, ModelHandle>();
}

template <typename Change>
auto ModelManager::Update(const std::string& camera_id, Change&& change) {
  std::lock_guard lock(write_mu_);
  auto next = std::make_shared<Snapshot>(*snapshot_.load());
  auto& slot = (*next)[camera_id];
  auto models =
      slot ? std::make_shared<CameraModels>(*slot) : std::make_shared<CameraModels>();
  auto result = change(*models);
  slot = std::move(models);
  snapshot_.store(std::move(next), std::memory_order_release);
  return result;
}

void ModelManager::Load(ModelHandle model) {
  std::string camera_id = model->camera_id;
  Update(camera_id, [&](CameraModels& m) {
    m.loaded[model->version] = model;
    return 0;
  });
}

Status ModelManager::SetAlias(const std::string& camera_id, const std::string& alias,
                              int64_t version) {
  return Update(camera_id, [&](CameraModels& m) {
    auto it = m.loaded.find(version);
    if (it == m.loaded.end()) {
      return FailedPrecondition("version " + std::to_string(version) + " of camera '" +
                                camera_id +
                                "' is not loaded; an alias may only point at a "
                                "loaded version");
    }
    m.aliases[alias] = it->second;
    return Status::Ok();
  });
}

void ModelManager::Unload(const std::string& camera_id, int64_t version) {
  Update(camera_id, [&](CameraModels& m) {
    for (const auto& [name, model] : m.aliases) {
      if (model->version == version) return 0;
    }
    m.loaded.erase(version);
    return 0;
  });
}

void ModelManager::Forget(const std::string& camera_id) {
  std::lock_guard lock(write_mu_);
  auto next = std::make_shared<Snapshot>(*snapshot_.load());
  next->erase(camera_id);
  snapshot_.store(std::move(next), std::memory_order_release);
}

}  // namespace luxpose::server
