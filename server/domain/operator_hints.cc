#include "server/domain/operator_hints.h"

#include "model/refusal.h"

namespace luxpose::server {

Status WithOperatorHint(const Status& s) {
  const std::optional<Reason> reason = ReasonOf(s);
  if (!reason || !IsOutside(*reason)) return s;
  return Status(s.code(),
                s.message() +
                    "; luxposectl plan says which runs cover it; set allow_extrapolation "
                    "to answer anyway",
                *s.info());
}

std::optional<RegisteredScale> RegisteredScaleWithHints(const Camera& camera) {
  auto scale = RegisteredScaleOf(camera);
  if (!scale) return std::nullopt;
  scale->marker_where = "the camera's marker side: luxposectl camera add --marker-mm";
  scale->focal_where = "the camera's intrinsics: fx";
  return scale;
}

}  // namespace luxpose::server
