// The calibration plan: which rail runs to add so that a camera's corrections hold over
// a workspace, from what its serving version was tested on.
//
// A version answers only inside what its runs covered (model/correction.h): where in
// the image its runs saw the marker (x/z and y/z, widened by Span::kImageMargin), and
// per light range the light it answers (model/edge_checks.h) and the depth it was trained
// on. The workspace is given in true coordinates; its corners are converted to where
// they appear in the image, and each range's measured depth to true depth by the
// range's own fit. What lies beyond is a gap (in depth: by more than half a rail step).
// An image gap is closed by rails at the workspace's lateral corners over its whole depth
// and light; a range's gap in depth or light by a rail at the centre under that range's
// share of the light. Planned light reaches 2% of the workspace's light beyond each end,
// so that a lamp set stop by stop reaches the ends. The runs use luxpose-rig's flags: a
// real rail can follow them, and the rig can render them.
//
// Pure; safe from any thread.
#pragma once

#include <string>
#include <vector>

#include "common/status.h"
#include "model/model_version.h"

namespace luxpose {

struct Workspace {
  double x_lo_mm = 0, x_hi_mm = 0;
  double y_lo_mm = 0, y_hi_mm = 0;
  double z_lo_mm = 0, z_hi_mm = 0;
  double lux_lo = 0, lux_hi = 0;
};

// One rail run, as luxpose-rig's --x-mm, --y-mm, --z-from, --z-to, --z-step, --lux-from
// and --lux-to take it.
struct PlannedRun {
  double x_mm = 0, y_mm = 0;
  double z_from_mm = 0, z_to_mm = 0, z_step_mm = 0;
  double lux_from = 0, lux_to = 0;
  std::string why;
};

// A part of the workspace the version was not tested on: "x/z", "y/z" (where in the
// image, x and y over z), "z" (true, mm) or "lux", the interval missing, and why.
struct CoverageGap {
  std::string what;
  double lo = 0, hi = 0;
  std::string why;
};

struct CalibrationPlan {
  std::vector<CoverageGap> gaps;
  std::vector<PlannedRun> runs;
  size_t stops = 0;  // of every planned run together
};

// INVALID_ARGUMENT for an empty or non-finite workspace (or one beyond the physical
// limits), or a step not in [1, 1000] mm. `version` is the camera's serving version,
// null when it has none (then the whole workspace is a gap).
Result<CalibrationPlan> PlanCalibration(const ModelVersion* version, const Workspace& w,
                                        double z_step_mm = 20);

}  // namespace luxpose
