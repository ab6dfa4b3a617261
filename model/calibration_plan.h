// The calibration plan: which rail runs to add so that a camera's corrections hold over
// a workspace, from what its serving version was tested on.
//
// A version answers only inside what its runs covered: per light range, the lux and the
// measured z they spanned, and x and y within 5 mm of theirs; and it uses x and y only
// where the runs moved them (model/identifiability.h). A workspace beyond that is a gap.
// A lateral gap is closed by rails at the workspace's lateral corners (true x and y then
// span it, and x and y become identifiable), a gap in z or light by a rail at its centre
// over the whole z and light range. The runs use luxpose-rig's flags: a real rail can
// follow them, and the rig can render them.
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

// A part of the workspace the version was not tested on: "x", "y", "z" or "lux", the
// interval missing, and why.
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
