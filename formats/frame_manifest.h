// A calibration run as a folder of frames: DIR/manifest.csv with the columns
// file,true_x_mm,true_y_mm,true_z_mm,lux and optional stop. Rows that share a stop are
// that stop's frames, in file order; a row without a stop is a stop of its own.
#pragma once

#include <string>
#include <vector>

#include "common/status.h"
#include "model/sample.h"

namespace luxpose {

struct FrameStop {
  // Ground truth, lux and stop; the measured pose is left at 0 for the server.
  Sample truth;
  std::vector<std::string> frame_paths;
  int line = 0;  // manifest line of the stop's first frame
};

// Where the stop's sample comes from, as its Sample.source: "stop0082_f000.png", or
// "stop0082_f000.png and 5 more" for a stop of several frames (file names only).
std::string SourceOf(const FrameStop& stop);

// INVALID_ARGUMENT naming the line for malformed rows, or frames of one stop that
// disagree on truth or lux.
Result<std::vector<FrameStop>> ReadFrameManifest(const std::string& dir);

// Appends `stop` to DIR/manifest.csv in the form ReadFrameManifest reads: one row per
// frame with the stop column (stop.truth.stop must be set), each frame a file in DIR
// named by its file name (no commas), numbers exact. Writes the header first when the
// file is new; the stop's rows are written together and flushed, so a manifest never
// holds part of a stop unless the write itself fails (INTERNAL, naming the file).
Status AppendToFrameManifest(const std::string& dir, const FrameStop& stop);

}  // namespace luxpose
