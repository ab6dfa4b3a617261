// ModelEvent: one change to a camera's model versions or aliases, as watchers see it.
//
// A plain value; copy it freely.
#pragma once

#include <cstdint>
#include <string>

namespace luxpose {

struct ModelEvent {
  // Numbered as luxpose.v1.ModelEvent.Kind (wire/events.cc asserts it). SYNCED (6) is
  // the watch stream's own marker, sent by the gRPC layer, never published.
  enum Kind {
    kAliasCurrent = 1,
    kAliasMoved = 2,
    kVersionCreated = 3,
    kVersionDeleted = 4,
    kCameraDeleted = 5,
    // The camera's extrinsics changed: version is the id of those in force now (0:
    // none), previous_version the id before.
    kExtrinsicsChanged = 7
  };
  Kind kind = kAliasMoved;
  std::string camera_id;
  std::string alias;
  int64_t version = 0;
  int64_t previous_version = 0;
  int64_t at_unix_ms = 0;
};

}  // namespace luxpose
