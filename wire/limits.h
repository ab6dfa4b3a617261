// Limits of the wire contract that the server enforces and the client library follows.
#pragma once

#include <cstddef>

namespace luxpose::wire {

// Measurements in one PredictBatchRequest. An answer is about 2.75x its request; at
// this count both stay near 1 MB, well inside a default client's 4 MB.
inline constexpr int kMaxBatchMeasurements = 10'000;

// ListRuns and ListModels answer in pages: at most page_size entries (0: as many as
// fit), and never more than kListPageBytes of them, so that a page always fits a
// default client's 4 MB.
inline constexpr int kMaxPageSize = 1'000;
inline constexpr size_t kListPageBytes = 3 << 20;

// An imported version, as the ModelVersion message: a trained one is tens of kB, and a
// version within VersionLimits stays well under this.
inline constexpr size_t kMaxImportBytes = 2 << 20;

// A GetReport answer carries at most this many training samples (every k-th beyond):
// with its 10,000 verifications and the version, it stays under 3 MB.
inline constexpr size_t kMaxReportSamples = 12'000;

}  // namespace luxpose::wire
