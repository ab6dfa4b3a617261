// Wall-clock time as stored and sent by luxpose: whole seconds (or the unit a field
// names: _ms, _us) since the Unix epoch, UTC. The one place a clock is read.
#pragma once

#include <chrono>
#include <cstdint>

namespace luxpose {

// Now in `Unit` (seconds, milliseconds, microseconds) since the Unix epoch.
template <typename Unit>
int64_t NowSinceEpoch() {
  return std::chrono::duration_cast<Unit>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

inline int64_t NowUnix() { return NowSinceEpoch<std::chrono::seconds>(); }
inline int64_t NowUnixMs() { return NowSinceEpoch<std::chrono::milliseconds>(); }
inline int64_t NowUnixMicros() { return NowSinceEpoch<std::chrono::microseconds>(); }

}  // namespace luxpose
