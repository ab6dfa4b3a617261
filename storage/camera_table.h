// CameraTable: the registered cameras of the registry, each with its light range
// boundaries and, for a camera that sends frames, its intrinsics and marker.
//
// Thread-safe: every call takes the store's one connection in turn (SharedDatabase);
// each write is one transaction. Handed out by Store::cameras().
#pragma once

#include <string>
#include <vector>

#include "common/status.h"
#include "model/camera.h"
#include "model/records.h"
#include "storage/shared_database.h"

namespace luxpose::storage {

class CameraTable {
 public:
  explicit CameraTable(SharedDatabase& shared) : mu_(shared.mu), db_(shared.db) {}
  CameraTable(const CameraTable&) = delete;
  CameraTable& operator=(const CameraTable&) = delete;

  // ALREADY_EXISTS if the id is taken. Sets created_at_unix.
  Result<Camera> Create(Camera camera);
  // NOT_FOUND if unknown.
  Result<Camera> Get(const std::string& camera_id);
  // For a camera registered without an image size, stores width x height (its first
  // frame's); a size already set stays. Returns the camera as stored after.
  Result<Camera> SetImageSizeIfUnset(const std::string& camera_id, int width, int height);
  // All cameras, or those of one cell, ordered by id.
  Result<std::vector<Camera>> List(const std::string& cell_id = "");
  // Deletes the camera with everything of it (runs, samples, versions, aliases,
  // extrinsics, verifications: the schema cascades) in one transaction, and tells the
  // other servers.
  Result<CameraDeletion> Delete(const std::string& camera_id);

 private:
  std::mutex& mu_;
  Database& db_;
};

}  // namespace luxpose::storage
