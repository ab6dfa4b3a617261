// fleet-load: a fleet of robots on PredictStream, as a plant runs it. Every camera of
// the fleet is registered with a production version; M robot streams, spread evenly
// over the replicas given, each send one measurement every 1/hz seconds and wait for
// its answer. M grows step by step until the p99 latency passes its limit, a tick finds
// the previous answer still missing, or an error appears; the last step that held is
// the sustained load.
#pragma once

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "bench/results.h"

namespace luxpose::bench {

struct FleetLoadArgs {
  std::vector<std::string> targets;  // the replicas, host:port each
  std::string csv;                   // the run the cameras' model is trained on
  int cameras = 1000;
  std::vector<int> streams = {60, 120, 240, 480, 720, 960, 1200, 1600, 2000, 2400, 3200};
  double hz = 30;
  double seconds = 5;            // measured per step, after a second of warm-up
  double p99_ms = 10;            // the limit
  std::vector<int> server_pids;  // for their resident size
};

void AddFleetLoadOptions(CLI::App& cmd, FleetLoadArgs& a);
int RunFleetLoad(const FleetLoadArgs& a, Results& results);

}  // namespace luxpose::bench
