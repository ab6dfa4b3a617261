// The command groups of luxposectl. Each Add*Commands adds its subcommands to the app, in
// the order the help lists them, with options of their own; the command given sets
// globals.action.
#pragma once

#include <CLI/CLI.hpp>

#include "client/cli/common.h"

namespace luxpose::cli {

// camera add, list, get, delete.
void AddCameraCommands(CLI::App& app, Globals& globals);
// camera extrinsics: a subcommand of `camera`.
void AddExtrinsicsCommand(CLI::App& camera, Globals& globals);
// upload, runs, delete-run.
void AddRunCommands(CLI::App& app, Globals& globals);
// train, report.
void AddTrainCommands(CLI::App& app, Globals& globals);
// models (list, show, diff, delete, activate, rollback, export, import).
void AddModelCommands(CLI::App& app, Globals& globals);
// predict, detect.
void AddPredictCommands(CLI::App& app, Globals& globals);
// evaluate.
void AddEvaluateCommand(CLI::App& app, Globals& globals);
// verify, drift.
void AddVerifyCommands(CLI::App& app, Globals& globals);
// health.
void AddHealthCommand(CLI::App& app, Globals& globals);
// plan: the rail runs that would cover a workspace.
void AddPlanCommand(CLI::App& app, Globals& globals);
// make-marker, make-board (local, no server).
void AddPrintCommands(CLI::App& app, Globals& globals);
// calibrate-intrinsics (local, no server).
void AddCalibrateCommand(CLI::App& app, Globals& globals);
// capture: a calibration run from a camera into a folder of frames.
void AddCaptureCommand(CLI::App& app, Globals& globals);

}  // namespace luxpose::cli
