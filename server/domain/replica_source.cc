#include "server/domain/replica_source.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>

#include "storage/change_feed.h"

namespace luxpose::server {

ReplicaSource::ReplicaSource(std::string db_url, storage::Store& store,
                             VersionManager& versions, ExtrinsicsManager& extrinsics,
                             EngineObserver& observer)
    : db_url_(std::move(db_url)),
      store_(store),
      versions_(versions),
      extrinsics_(extrinsics),
      observer_(observer) {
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
        if (!warned) observer_.OnReplicaFeed(false);
        warned = true;
        for (int i = 0; i < 5 && !stopping_; ++i) std::this_thread::sleep_for(100ms);
        continue;
      }
      feed = std::move(opened).value();
      warned = false;
      // Notifications sent while not listening are lost: take everything from the store.
      if (Status s = SyncAll(); !s.ok()) spdlog::warn("resync: {}", s.ToString());
      spdlog::info("following the model changes of other servers");
      observer_.OnReplicaFeed(true);
    }
    auto cameras = feed->Wait(200ms);
    if (!cameras.ok()) {
      spdlog::warn("{}; reconnecting", cameras.status().message());
      observer_.OnReplicaFeed(false);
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
  LUXPOSE_ASSIGN_OR_RETURN(bool stored, versions_.Sync(camera_id));
  return stored ? extrinsics_.Sync(camera_id) : Status::Ok();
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
