#include "server/model_manager.h"

namespace luxpose::server {

ModelManager::ModelManager() : snapshot_(std::make_shared<const Snapshot>()) {}

std::shared_ptr<const ModelManager::CameraModels> ModelManager::Find(
    const std::string& camera_id) const {
  std::shared_ptr<const Snapshot> snap = snapshot_.load(std::memory_order_acquire);
  auto it = snap->find(camera_id);
  return it == snap->end() ? nullptr : it->second;
}

ModelHandle ModelManager::Serving(const std::string& camera_id) const {
  auto models = Find(camera_id);
  return models ? models->serving : nullptr;
}

ModelHandle ModelManager::Loaded(const std::string& camera_id, int64_t version) const {
  auto models = Find(camera_id);
  if (!models) return nullptr;
  auto it = models->loaded.find(version);
  return it == models->loaded.end() ? nullptr : it->second;
}

void ModelManager::Publish(ModelHandle model, bool serve) {
  std::lock_guard lock(write_mu_);
  auto next = std::make_shared<Snapshot>(*snapshot_.load());
  auto& slot = (*next)[model->camera_id];
  auto models =
      slot ? std::make_shared<CameraModels>(*slot) : std::make_shared<CameraModels>();
  models->loaded[model->version] = model;
  if (serve && (!models->serving || models->serving->version < model->version)) {
    models->serving = model;
  }
  slot = std::move(models);
  snapshot_.store(std::move(next), std::memory_order_release);
}

void ModelManager::Forget(const std::string& camera_id) {
  std::lock_guard lock(write_mu_);
  auto next = std::make_shared<Snapshot>(*snapshot_.load());
  next->erase(camera_id);
  snapshot_.store(std::move(next), std::memory_order_release);
}

}  // namespace luxpose::server
