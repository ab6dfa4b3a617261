// Wall-clock time as stored and sent by luxpose: whole seconds since the Unix epoch.
#pragma once

#include <chrono>
#include <cstdint>

namespace luxpose {

inline int64_t NowUnix() {
  return std::chrono::duration_cast<std::chrono::seconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

}  // namespace luxpose
