// ExtrinsicsManager: every camera's extrinsics in force (robot_T_camera), in memory for
// the predict path, in step with the store.
//
// Readers (Predict) take a snapshot without a lock; changes (set, clear, rollback, or
// a sync with what another server stored) go to the store first, then to memory, and
// are published as EXTRINSICS_CHANGED model events, so replicas and robots follow.
// Thread-safe.
#pragma once

#include <atomic>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include "common/status.h"
#include "model/extrinsics.h"
#include "server/domain/model_events.h"
#include "storage/store.h"

namespace luxpose::server {

class ExtrinsicsManager {
 public:
  // `store` and `events` must outlive the manager.
  ExtrinsicsManager(storage::Store& store, ModelEvents& events);

  // Reads every camera's extrinsics in force from the store.
  Status LoadAll();
  // The camera's extrinsics in force, or null.
  ExtrinsicsHandle Of(const std::string& camera_id) const;

  // The changes an operator makes, each answering what was stored (none: cleared).
  // From point pairs (least squares; INVALID_ARGUMENT for too few, degenerate or
  // non-finite pairs), from a transform (INVALID_ARGUMENT unless a proper rotation), or
  // cleared (none). NOT_FOUND for an unknown camera.
  Result<std::optional<Extrinsics>> FitFromPairs(const std::string& camera_id,
                                                 const std::vector<PointPair>& pairs,
                                                 bool with_scale,
                                                 const std::string& set_by);
  Result<std::optional<Extrinsics>> SetTransform(const std::string& camera_id,
                                                 const std::optional<RigidTransform>& t,
                                                 const std::string& set_by);
  // Undoes the camera's last change still in force.
  Result<std::optional<Extrinsics>> Rollback(const std::string& camera_id);
  // The camera's extrinsics in force as stored (none: none), and every change of them.
  Result<std::optional<Extrinsics>> Current(const std::string& camera_id);
  Result<std::vector<ExtrinsicsChange>> History(const std::string& camera_id);
  // Brings the camera's extrinsics in memory to the store's (changed by another
  // server), publishing when they differ.
  Status Sync(const std::string& camera_id);
  // The cameras with extrinsics in memory.
  std::vector<std::string> Cameras() const;
  // Drops the camera (deleted), without an event: its deletion is one.
  void Forget(const std::string& camera_id);

 private:
  using Snapshot = std::unordered_map<std::string, ExtrinsicsHandle>;
  // Stores `e` (none: clear) by `set_by`, then makes it the camera's in memory.
  Result<std::optional<Extrinsics>> Set(const std::string& camera_id,
                                        const std::optional<Extrinsics>& e,
                                        const std::string& set_by);
  // Memory and the event, after the store; called with write_mu_ held.
  void Install(const std::string& camera_id, const std::optional<Extrinsics>& e);

  storage::Store& store_;
  ModelEvents& events_;
  std::atomic<std::shared_ptr<const Snapshot>> snapshot_;
  // Serializes changes, so memory moves in the store's order.
  std::mutex write_mu_;
};

}  // namespace luxpose::server
