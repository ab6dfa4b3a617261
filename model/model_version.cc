#include "model/model_version.h"

#include "common/text.h"

namespace luxpose {

const char* MethodName(Method m) {
  switch (m) {
    case Method::kSimple:
      return "simple";
    case Method::kFixed:
      return "fixed";
    default:
      return "auto";
  }
}

Result<Method> ParseMethod(const std::string& name) {
  for (Method m : {Method::kSimple, Method::kFixed, Method::kAuto}) {
    if (name == MethodName(m)) return m;
  }
  return InvalidArgument("method " + Quoted(name) +
                         " is unknown; use simple (one range), fixed (the camera's "
                         "boundaries) or auto (boundaries searched by held-out error)");
}

}  // namespace luxpose
