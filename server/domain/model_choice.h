// Which model a request wants, and the one that answers it: a version number, an alias,
// or (neither) production, with the errors a client can act on.
#pragma once

#include <cstdint>
#include <string>

#include "common/status.h"
#include "model/model_version.h"
#include "server/domain/version_manager.h"
#include "storage/store.h"

namespace luxpose::server {

struct ModelChoice {
  int64_t version = 0;
  std::string alias;
};

// The model `choice` names for the camera, pinned for the caller. INVALID_ARGUMENT for
// a negative version or both given, NOT_FOUND for an unknown camera, version or alias,
// FAILED_PRECONDITION for a camera without a trained model.
Result<ModelHandle> ChooseModel(VersionManager& versions, storage::Store& store,
                                const std::string& camera_id, const ModelChoice& choice);

}  // namespace luxpose::server
