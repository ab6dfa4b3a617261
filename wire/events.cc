#include "wire/events.h"

namespace luxpose::wire {
namespace {

// ModelEvent::Kind is numbered as the wire's, so that the conversion is a cast.
constexpr bool SameNumber(ModelEvent::Kind k, v1::ModelEvent::Kind w) {
  return static_cast<int>(k) == static_cast<int>(w);
}
static_assert(SameNumber(ModelEvent::kAliasCurrent, v1::ModelEvent::ALIAS_CURRENT));
static_assert(SameNumber(ModelEvent::kAliasMoved, v1::ModelEvent::ALIAS_MOVED));
static_assert(SameNumber(ModelEvent::kVersionCreated, v1::ModelEvent::VERSION_CREATED));
static_assert(SameNumber(ModelEvent::kVersionDeleted, v1::ModelEvent::VERSION_DELETED));
static_assert(SameNumber(ModelEvent::kCameraDeleted, v1::ModelEvent::CAMERA_DELETED));
static_assert(SameNumber(ModelEvent::kExtrinsicsChanged,
                         v1::ModelEvent::EXTRINSICS_CHANGED));

}  // namespace

void ToProto(const AliasMove& m, v1::AliasState* p) {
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
