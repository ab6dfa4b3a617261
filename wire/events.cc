#include "wire/events.h"

namespace luxpose::wire {

void ToProto(const storage::AliasMove& m, v1::AliasState* p) {
  p->set_camera_id(m.camera_id);
  p->set_alias(m.alias);
  p->set_version(m.version);
  p->set_previous_version(m.previous_version);
}

void ToProto(const ModelEvent& e, v1::ModelEvent* p) {
  p->set_kind(static_cast<v1::ModelEvent::Kind>(e.kind));
  p->set_camera_id(e.camera_id);
  p->set_alias(e.alias);
  p->set_version(e.version);
  p->set_previous_version(e.previous_version);
  p->set_at_unix_ms(e.at_unix_ms);
}

}  // namespace luxpose::wire
