#include "server/domain/operator_hints.h"

#include "model/refusal.h"

namespace luxpose::server {
namespace {

bool IsOutside(const std::string& reason) {
  for (Reason r : {Reason::kOutsideLuxSpan, Reason::kOutsideDepthSpan,
                   Reason::kOutsideImageSpan, Reason::kOutsideLateralSpan})
    if (reason == ReasonName(r)) return true;
  return false;
}

}  // namespace

Status WithOperatorHint(const Status& s) {
  if (s.ok() || s.info() == nullptr || !IsOutside(s.info()->reason)) return s;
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
