// camera extrinsics: where a camera sits in its robot's frame, fitted from point pairs,
// given as a matrix, cleared, listed with its history, rolled back.
#include <memory>

#include "client/answer_json.h"
#include "client/cli/commands.h"
#include "client/extrinsics_files.h"
#include "client/text_output.h"

namespace luxpose::cli {
namespace {

struct ExtrinsicsOptions {
  std::string camera_id;
  std::string pairs_file, matrix_file;
  bool with_scale = false, clear = false, history = false, rollback = false;
};

int PrintAnswer(const Result<v1::ExtrinsicsResponse>& r, const Globals& g) {
  return Emit(g, r, PrintExtrinsics);
}

int Set(const ExtrinsicsOptions& o, const Globals& g, Client& client) {
  v1::SetExtrinsicsRequest req;
  req.set_camera_id(o.camera_id);
  req.set_with_scale(o.with_scale);
  if (!o.pairs_file.empty()) {
    auto pairs = ReadPointPairsCsv(o.pairs_file);
    if (!pairs.ok())
      return Fail(
          Status(pairs.status().code(), o.pairs_file + ": " + pairs.status().message()));
    *req.mutable_pairs() = std::move(*pairs);
  } else if (!o.matrix_file.empty()) {
    auto t = ReadTransformFile(o.matrix_file);
    if (!t.ok())
      return Fail(Status(t.status().code(), o.matrix_file + ": " + t.status().message()));
    *req.mutable_transform() = std::move(*t);
  } else {
    req.set_clear(true);
  }
  return PrintAnswer(client.SetExtrinsics(req), g);
}

int Run(const ExtrinsicsOptions& o, const Globals& g, Client& client) {
  if (o.history)
    return Emit(g, client.ListExtrinsics(o.camera_id), PrintExtrinsicsHistory);
  if (o.rollback) return PrintAnswer(client.RollbackExtrinsics(o.camera_id), g);
  if (o.pairs_file.empty() && o.matrix_file.empty() && !o.clear)
    return PrintAnswer(client.GetExtrinsics(o.camera_id), g);
  return Set(o, g, client);
}

}  // namespace

void AddExtrinsicsCommand(CLI::App& camera, Globals& g) {
  auto o = std::make_shared<ExtrinsicsOptions>();
  auto* cmd = camera.add_subcommand(
      "extrinsics",
      "the camera's pose in its robot's frame (robot_T_camera): show it, fit it from "
      "point pairs, set it from a matrix, clear it, list its history, roll it back");
  cmd->add_option("id", o->camera_id)->required();
  auto* pairs = cmd->add_option(
      "--pairs", o->pairs_file,
      "CSV of camera_x_mm,camera_y_mm,camera_z_mm,robot_x_mm,robot_y_mm,robot_z_mm: "
      "corrected camera positions and where the robot reached them (3 at least)");
  auto* scale =
      cmd->add_flag("--with-scale", o->with_scale, "with --pairs: fit a scale too");
  auto* matrix = cmd->add_option(
      "--matrix", o->matrix_file,
      "a 4x4 or 3x4 row-major robot_T_camera in JSON or YAML (translation in mm)");
  auto* clear = cmd->add_flag("--clear", o->clear, "the camera has no extrinsics");
  auto* history = cmd->add_flag("--history", o->history, "every change, oldest first");
  auto* rollback =
      cmd->add_flag("--rollback", o->rollback, "undo the latest change still in force");
  for (auto* a : {pairs, matrix, clear, history, rollback}) {
    for (auto* b : {pairs, matrix, clear, history, rollback})
      if (a != b) a->excludes(b);
  }
  scale->needs(pairs);
  OnParsed(cmd, g, [o, &g](Client& c) { return Run(*o, g, c); });
}

}  // namespace luxpose::cli
