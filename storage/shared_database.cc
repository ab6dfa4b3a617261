#include "storage/shared_database.h"

#include "storage/change_feed.h"

namespace luxpose::storage {

Status RequireCamera(Database& db, const std::string& camera_id, CameraLock lock) {
  const bool for_update =
      lock == CameraLock::kForUpdate && db.dialect() == Dialect::kPostgres;
  LUXPOSE_ASSIGN_OR_RETURN(
      auto s, db.Prepare(for_update ? "SELECT 1 FROM cameras WHERE id = ? FOR UPDATE"
                                    : "SELECT 1 FROM cameras WHERE id = ?"));
  s.Bind(1, camera_id);
  if (s.Step()) return Status::Ok();
  LUXPOSE_RETURN_IF_ERROR(s.status());
  return NotFound("camera '" + camera_id + "' is not registered",
                  ErrorInfo{"CAMERA_NOT_FOUND", {}});
}

Status NotifyModelsChanged(Database& db, const std::string& camera_id) {
  if (db.dialect() != Dialect::kPostgres) return Status::Ok();
  LUXPOSE_ASSIGN_OR_RETURN(
      auto s, db.Prepare(std::string("SELECT pg_notify('") + kModelsChannel + "', ?)"));
  s.Bind(1, camera_id);
  return s.Run();
}

}  // namespace luxpose::storage
