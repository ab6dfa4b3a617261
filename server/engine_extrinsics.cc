// The Engine's camera extrinsics: robot_T_camera fitted from point pairs or given,
// stored with its history, and in memory for every answer.
#include <spdlog/spdlog.h>

#include "server/engine.h"

namespace luxpose::server {

Result<std::optional<Extrinsics>> Engine::FitExtrinsics(
    const std::string& camera_id, const std::vector<PointPair>& pairs, bool with_scale,
    const std::string& set_by) {
  LUXPOSE_RETURN_IF_ERROR(ValidateId("camera id", camera_id));
  LUXPOSE_ASSIGN_OR_RETURN(auto fit, luxpose::FitExtrinsics(pairs, with_scale));
  LUXPOSE_RETURN_IF_ERROR(ValidateTransform(fit.transform));
  Extrinsics e;
  e.transform = fit.transform;
  e.source = "pairs";
  e.pairs = static_cast<int64_t>(pairs.size());
  e.rms_mm = fit.rms_mm;
  e.max_residual_mm = fit.max_residual_mm;
  e.residuals_mm = std::move(fit.residuals_mm);
  LUXPOSE_ASSIGN_OR_RETURN(auto stored, extrinsics_.Set(camera_id, e, set_by));
  spdlog::info("camera {}: extrinsics {} from {} pairs (RMS {:.3f} mm, max {:.3f} mm)",
               camera_id, stored->id, pairs.size(), fit.rms_mm, fit.max_residual_mm);
  return stored;
}

Result<std::optional<Extrinsics>> Engine::SetExtrinsics(
    const std::string& camera_id, const std::optional<RigidTransform>& t,
    const std::string& set_by) {
  LUXPOSE_RETURN_IF_ERROR(ValidateId("camera id", camera_id));
  std::optional<Extrinsics> e;
  if (t) {
    LUXPOSE_RETURN_IF_ERROR(ValidateTransform(*t));
    e.emplace();
    e->transform = *t;
    e->source = "matrix";
  }
  LUXPOSE_ASSIGN_OR_RETURN(auto stored, extrinsics_.Set(camera_id, e, set_by));
  spdlog::info("camera {}: extrinsics {}", camera_id,
               stored ? "set from a matrix (" + std::to_string(stored->id) + ")"
                      : std::string("cleared"));
  return stored;
}

Result<std::optional<Extrinsics>> Engine::GetExtrinsics(const std::string& camera_id) {
  LUXPOSE_RETURN_IF_ERROR(ValidateId("camera id", camera_id));
  return store_->CurrentExtrinsics(camera_id);
}

Result<std::vector<ExtrinsicsChange>> Engine::ExtrinsicsHistory(
    const std::string& camera_id) {
  LUXPOSE_RETURN_IF_ERROR(ValidateId("camera id", camera_id));
  return store_->ExtrinsicsHistory(camera_id);
}

Result<std::optional<Extrinsics>> Engine::RollbackExtrinsics(
    const std::string& camera_id) {
  LUXPOSE_RETURN_IF_ERROR(ValidateId("camera id", camera_id));
  return extrinsics_.Rollback(camera_id);
}

}  // namespace luxpose::server
