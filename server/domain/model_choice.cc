#include "server/domain/model_choice.h"

#include "common/text.h"
#include "model/refusal.h"

namespace luxpose::server {

Result<ModelHandle> ChooseModel(VersionManager& versions, storage::Store& store,
                                const std::string& camera_id, const ModelChoice& choice) {
  if (choice.version < 0) {
    return InvalidArgument("version " + std::to_string(choice.version) +
                           " is negative; accepted: 0 (production) or a version number");
  }
  if (choice.version > 0 && !choice.alias.empty()) {
    return InvalidArgument("give a version or an alias, not both",
                           ErrorInfo{"VERSION_AND_ALIAS", {}});
  }
  if (!choice.alias.empty()) LUXPOSE_RETURN_IF_ERROR(ValidateId("alias", choice.alias));
  if (choice.version > 0) {
    // An older version is loaded once, on first use, and stays loaded.
    return versions.Load(camera_id, choice.version);
  }
  const std::string& alias = choice.alias.empty() ? kProductionAlias : choice.alias;
  if (ModelHandle model = versions.Aliased(camera_id, alias)) return model;
  LUXPOSE_RETURN_IF_ERROR(ValidateCameraId(camera_id));
  LUXPOSE_RETURN_IF_ERROR(store.cameras().Get(camera_id).status());
  if (choice.alias.empty()) {
    Refusal r;
    r.reason = Reason::kNoModel;
    r.camera_id = camera_id;
    return ToStatus(r);
  }
  return NotFound("camera '" + camera_id + "' has no alias " + Quoted(choice.alias),
                  ErrorInfo{"ALIAS_NOT_FOUND", {{"alias", Printable(choice.alias, 64)}}});
}

}  // namespace luxpose::server
