#include "server/domain/replica_source.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>

#include "storage/change_feed.h"

namespace luxpose::server {

ReplicaSource::ReplicaSource(std::string db_url, storage::Store& store,
                             VersionManager& versions, ExtrinsicsManager& extrinsics)
    : db_url_(std::move(db_url)),
      store_(store),
      versions_(versions),
      extrinsics_(extrinsics) {
  follower_ = std::thread([this] { Follow(); });
}

ReplicaSource::~ReplicaSource() {
  stopping_ = true;
  if (follower_.joinable()) follower_.join();
}

void ReplicaSource::Follow() {
  using namespace std::chrono_literals;
  std::unique_ptr<storage::ChangeFeed> feed;
  bool warned = false;
  while (!stopping_) {
    if (!feed) {
      auto opened = storage::ChangeFeed::Open(db_url_);
      if (!opened.ok()) {
        if (!warned) spdlog::warn("{}; retrying", opened.status().message());
        if (!warned) versions_.observer_.OnReplicaFeed(false);
        warned = true;
        for (int i = 0; i < 5 && !stopping_; ++i) std::this_thread::sleep_for(100ms);
        continue;
      }
      feed = std::move(opened).value();
      warned = false;
      // Notifications sent while not listening are lost: take everything from the store.
      if (Status s = SyncAll(); !s.ok()) spdlog::warn("resync: {}", s.ToString());
      spdlog::info("following the model changes of other servers");
      versions_.observer_.OnReplicaFeed(true);
    }
    auto cameras = feed->Wait(200ms);
    if (!cameras.ok()) {
      spdlog::warn("{}; reconnecting", cameras.status().message());
      versions_.observer_.OnReplicaFeed(false);
      feed.reset();
      continue;
    }
    std::sort(cameras->begin(), cameras->end());
    cameras->erase(std::unique(cameras->begin(), cameras->end()), cameras->end());
    for (const std::string& camera_id : *cameras) {
      if (Status s = SyncCamera(camera_id); !s.ok())
        spdlog::warn("camera {}: sync: {}", camera_id, s.ToString());
    }
  }
}

Status ReplicaSource::SyncCamera(const std::string& camera_id) {
  std::lock_guard lock(versions_.mu_);
  auto camera = store_.cameras().Get(camera_id);
  if (!camera.ok()) {
    if (camera.status().code() != Code::kNotFound) return camera.status();
    if (!versions_.models_.Aliases(camera_id).empty() ||
        versions_.versions_.count(camera_id)) {
      versions_.Forget(camera_id);
    }
    return Status::Ok();
  }
  LUXPOSE_RETURN_IF_ERROR(SyncVersions(camera_id));
  LUXPOSE_RETURN_IF_ERROR(SyncAliases(camera_id));
  return extrinsics_.Sync(camera_id);
}

Status ReplicaSource::SyncVersions(const std::string& camera_id) {
  LUXPOSE_ASSIGN_OR_RETURN(auto numbers, store_.versions().ListNumbers(camera_id));
  std::set<int64_t> now;
  for (const auto& n : numbers) now.insert(n.second);
  std::set<int64_t>& known = versions_.versions_[camera_id];
  for (int64_t v : now) {
    if (!known.count(v))
      versions_.events_.Publish({ModelEvent::kVersionCreated, camera_id, "", v, 0, 0});
  }
  for (int64_t v : known) {
    if (now.count(v)) continue;
    versions_.models_.Unload(camera_id, v);
    versions_.events_.Publish({ModelEvent::kVersionDeleted, camera_id, "", v, 0, 0});
    versions_.observer_.OnVersionDeleted(camera_id, v);
  }
  known = std::move(now);
  return Status::Ok();
}

Status ReplicaSource::SyncAliases(const std::string& camera_id) {
  LUXPOSE_ASSIGN_OR_RETURN(auto stored, store_.versions().ListAliases(camera_id));
  std::map<std::string, int64_t> memory = versions_.models_.Aliases(camera_id);
  for (const AliasMove& a : stored) {
    auto it = memory.find(a.alias);
    if (it != memory.end() && it->second == a.version) continue;
    LUXPOSE_ASSIGN_OR_RETURN(auto model, versions_.Load(camera_id, a.version));
    if (it == memory.end()) versions_.observer_.OnVersion(*model);
    LUXPOSE_RETURN_IF_ERROR(versions_.PublishAlias(
        {camera_id, a.alias, a.version, it == memory.end() ? 0 : it->second}));
  }
  return Status::Ok();
}

Status ReplicaSource::SyncAll() {
  LUXPOSE_ASSIGN_OR_RETURN(auto aliases, store_.versions().ListAliases());
  LUXPOSE_ASSIGN_OR_RETURN(auto placed, store_.extrinsics().AllCurrent());
  std::vector<std::string> cameras = extrinsics_.Cameras();
  for (const auto& a : aliases) cameras.push_back(a.camera_id);
  for (const auto& p : placed) cameras.push_back(p.first);
  std::sort(cameras.begin(), cameras.end());
  cameras.erase(std::unique(cameras.begin(), cameras.end()), cameras.end());
  for (const std::string& c : cameras) LUXPOSE_RETURN_IF_ERROR(SyncCamera(c));
  return Status::Ok();
}

}  // namespace luxpose::server
