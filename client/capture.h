// Capturing a calibration run from a camera (`luxposectl capture`): each rail stop's
// frames read from a vision::FrameSource and written into the run's folder as PNG, then
// measured as the server will measure them on upload (the camera's detector on each
// frame decoded from its file, the stop from its settled frames), and only then added to
// the folder's manifest.csv (formats/frame_manifest.h), so that the manifest only ever
// holds whole, checked stops.
//
// Plain functions; a FrameSource has one reader at a time.
#pragma once

#include <functional>
#include <set>
#include <string>
#include <vector>

#include "common/status.h"
#include "formats/frame_manifest.h"
#include "model/calibration_plan.h"
#include "model/sample.h"
#include "vision/detector.h"
#include "vision/frame_source.h"
#include "vision/stop.h"

namespace luxpose::capture {

// Frames per stop by default. The server measures a stop from its settled frames
// (vision/settle.h): the median of the later half of the frames is the reference, so
// the frames a camera takes to refocus and re-expose after the rail stops must be
// fewer than half of them. 12 leave it 6 frames (0.2 s at 30 frames/s; the rig's
// autofocus blurs frames 0-3 of a stop); with fewer than 3 frames nothing is settled.
inline constexpr int kDefaultFramesPerStop = 12;

// The stops of a run, in order: the truth of each (true x, y, z) and its number in
// the run (`stop`, from 0, as the manifest's stop column and luxpose-rig number them).
std::vector<Sample> StopsOf(const PlannedRun& run);

// "stop0003_f011.png": frame 11 of stop 3, named as luxpose-rig names it.
std::string FrameFileName(int stop, int frame);

// The light at the marker, read by `command` run through /bin/sh with the stop's true
// position in its environment (LUXPOSE_X_MM, LUXPOSE_Y_MM, LUXPOSE_Z_MM, and
// LUXPOSE_STOP: the stop's number from 1; set in this process's environment, which the
// command inherits): its standard output, trimmed, is the lux.
// INVALID_ARGUMENT when it exits non-zero or prints anything but a number >= 0.
Result<double> LuxFromCommand(const std::string& command, const Sample& stop);

// The numbers of the stops `dir`'s manifest already holds (none without a manifest).
// INVALID_ARGUMENT when one of them is not among `stops` or lies at another position
// than that stop: the folder holds another run.
Result<std::set<int>> StopsInManifest(const std::string& dir,
                                      const std::vector<Sample>& stops);

// Called after each frame written, with the frames written so far.
using FrameProgress = std::function<void(int written)>;

// Reads `count` frames of `stop` (truth, lux and number set) from `source` and writes
// each into `dir` as FrameFileName's PNG as it arrives. OUT_OF_RANGE when the source
// ends first; INTERNAL when a file cannot be written.
Result<FrameStop> RecordStop(vision::FrameSource& source, const std::string& dir,
                             const Sample& stop, int count,
                             const FrameProgress& progress = nullptr);

// A recorded stop measured as an upload without --drop-first measures it: each frame
// decoded from its file (vision::DecodeFrame), the detector's tracked marker, the median
// of the settled frames. FAILED_PRECONDITION when the marker is in none of them (the
// message says how many frames and candidates); INVALID_ARGUMENT for a frame the
// camera's intrinsics do not fit or a file that is no image.
Result<vision::StopMeasurement> MeasureStop(const vision::MarkerDetector& detector,
                                            const FrameStop& stop);

}  // namespace luxpose::capture
