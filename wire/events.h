// Wire forms of alias moves and model events (luxpose.v1 AliasState, ModelEvent).
// Pure functions; safe from any thread.
#pragma once

#include "luxpose/v1/model_management.pb.h"
#include "model/model_event.h"
#include "model/records.h"

namespace luxpose::wire {

namespace v1 = ::luxpose::v1;

void ToProto(const AliasMove& m, v1::AliasState* p);
void ToProto(const ModelEvent& e, v1::ModelEvent* p);

}  // namespace luxpose::wire
