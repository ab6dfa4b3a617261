#include "model/model_version.h"

#include <algorithm>

#include "common/text.h"

namespace luxpose {

const char* MethodName(Method m) {
  switch (m) {
    case Method::kSimple:
      return "simple";
    case Method::kFixed:
      return "fixed";
    case Method::kFixedFallback:
      return "fixed-fallback";
    case Method::kFixedShrunk:
      return "fixed-shrunk";
    case Method::kAuto:
      return "auto";
  }
  return "unknown";
}

Result<Method> ParseMethod(const std::string& name) {
  for (Method m : {Method::kSimple, Method::kFixed, Method::kAuto, Method::kFixedFallback,
                   Method::kFixedShrunk}) {
    if (name == MethodName(m)) return m;
  }
  return InvalidArgument("method " + Quoted(name) +
                         " is unknown; use simple (one range), fixed (the camera's "
                         "boundaries), fixed-fallback (those, a range with too few "
                         "samples served by the one-range fit), fixed-shrunk (those, "
                         "each range pulled toward the one-range fit) or auto "
                         "(boundaries searched by held-out error)");
}

ModelVersion Quarantined(const ModelVersion& identity, const std::string& reason) {
  constexpr size_t kMaxReason = 512;
  ModelVersion m;
  m.camera_id = identity.camera_id;
  m.version = identity.version;
  m.trained_at_unix = identity.trained_at_unix;
  m.run_ids = identity.run_ids;
  m.server_build = identity.server_build.substr(0, kMaxReason);
  m.origin = identity.origin;
  m.method = Method::kSimple;
  m.light_ranges = LightRanges();
  RangeModel none;
  none.lux_hi = m.light_ranges.hi(0);
  none.skipped_reason = "quarantined";
  m.ranges = {none};
  m.quarantined = reason.empty() ? "quarantined" : reason.substr(0, kMaxReason);
  return m;
}

Span ImageSpanOf(const ModelVersion& v) {
  Span image = Span::Empty();
  for (const RangeModel& r : v.ranges) {
    if (!r.fit) continue;
    const Span& s = r.fit->span;
    image.u_min = std::min(image.u_min, s.u_min),
    image.u_max = std::max(image.u_max, s.u_max);
    image.v_min = std::min(image.v_min, s.v_min),
    image.v_max = std::max(image.v_max, s.v_max);
  }
  return image;
}

}  // namespace luxpose
