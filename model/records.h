// What the registry keeps about a camera beside its samples and model versions: its
// calibration runs, alias moves, extrinsics changes and what a deletion removed. Plain
// values shared by storage/, wire/ and the server, below all three; no I/O.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "model/extrinsics.h"
#include "model/sample.h"

namespace luxpose {

struct RunMeta {
  std::string note;
  std::string source_file;
  // Client-chosen; empty: none. At most one complete run of a camera has a given key.
  std::string idempotency_key;
};

struct Run {
  int64_t id = 0;
  std::string camera_id;
  RunMeta meta;
  int64_t created_at_unix = 0;
  int64_t samples = 0;
  double lux_min = 0;
  double lux_max = 0;
  double measured_z_min_mm = 0;
  double measured_z_max_mm = 0;
};

// An alias move: where it points now, and where it pointed before (0: nowhere).
struct AliasMove {
  std::string camera_id;
  std::string alias;
  int64_t version = 0;
  int64_t previous_version = 0;
};

// One change of a camera's extrinsics: a set (`extrinsics`) or a clear, and whether a
// rollback undid it since.
struct ExtrinsicsChange {
  int64_t id = 0;
  bool cleared = false;
  bool rolled_back = false;
  Extrinsics extrinsics;  // set_by and set_at_unix also for a clear
};

inline constexpr const char* kProductionAlias = "production";

struct CameraDeletion {
  int64_t runs = 0;
  int64_t samples = 0;
  int64_t versions = 0;
};

// The samples to train on and the runs they came from.
struct TrainingSet {
  std::vector<int64_t> run_ids;
  std::vector<Sample> samples;
};

}  // namespace luxpose
