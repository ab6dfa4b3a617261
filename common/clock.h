// Wall-clock time as stored and sent by luxpose: whole seconds (or the unit a field
// names: _ms, _us) since the Unix epoch, UTC. The one place a clock is read.
#pragma once

#include <chrono>
#include <cstdint>
#include <ctime>
#include <string>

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

// Seconds since the epoch as ISO 8601 UTC ("2026-12-21T23:35:40Z"); "-" for 0 (unset).
inline std::string IsoUtc(int64_t unix_seconds) {
  if (unix_seconds == 0) return "-";
  const std::time_t t = static_cast<std::time_t>(unix_seconds);
  std::tm tm{};
  if (gmtime_r(&t, &tm) == nullptr) return std::to_string(unix_seconds);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return text;
}

}  // namespace luxpose
