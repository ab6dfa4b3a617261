// camera add, list, get, delete.
#include "wire/camera.h"

#include <memory>
#include <vector>

#include "client/answer_json.h"
#include "client/cli/commands.h"
#include "client/text_output.h"
#include "model/light_ranges.h"
#include "vision/intrinsics_yaml.h"

namespace luxpose::cli {
namespace {

using nlohmann::json;

struct CameraOptions {
  std::string camera_id;
  std::string cell_id;
  std::string description;
  std::string ranges;
  bool single_range = false;
  uint32_t min_samples = 0;
  std::string intrinsics_file;
  std::string dictionary = "DICT_6X6_250";
  double marker_mm = 0;
  std::vector<int> marker_ids;
};

// The camera's intrinsics and marker, from --intrinsics, --dictionary, --marker-mm and
// --marker-id.
Status SetIntrinsics(const CameraOptions& o, v1::Camera& c) {
  if (o.intrinsics_file.empty()) {
    if (o.marker_mm > 0 || !o.marker_ids.empty()) {
      return InvalidArgument("--marker-mm and --marker-id need --intrinsics FILE.yml");
    }
    return Status::Ok();
  }
  LUXPOSE_ASSIGN_OR_RETURN(auto in, vision::ReadIntrinsicsYaml(o.intrinsics_file));
  if (o.marker_mm <= 0) {
    return InvalidArgument(
        "--marker-mm is required with --intrinsics: the marker's side length in mm sets "
        "the scale of every pose");
  }
  wire::ToProto(VisionConfig{in, MarkerSpec{o.dictionary, o.marker_ids, o.marker_mm}},
                &c);
  return Status::Ok();
}

int CameraAdd(const CameraOptions& o, const Globals& g, Client& client) {
  v1::RegisterCameraRequest req;
  v1::Camera* c = req.mutable_camera();
  c->set_id(o.camera_id);
  c->set_cell_id(o.cell_id);
  c->set_description(o.description);
  c->set_min_samples_per_range(o.min_samples);
  req.set_single_range(o.single_range);
  auto b = ParseBoundaries(o.ranges);
  if (!b.ok()) return Fail(b.status());
  for (double v : *b) c->add_boundaries_lux(v);
  if (Status s = SetIntrinsics(o, *c); !s.ok()) return Fail(s);
  return Emit(g, client.RegisterCamera(req), [](const v1::Camera& c) {
    Print(
        "registered camera {} (cell '{}'), light ranges {} lux, min {} samples per "
        "range\n",
        c.id(), c.cell_id(), BoundariesText(c.boundaries_lux()),
        c.min_samples_per_range());
  });
}

int CameraList(const CameraOptions& o, const Globals& g, Client& client) {
  auto r = client.ListCameras(o.cell_id);
  if (!r.ok()) return Fail(r.status());
  return Emit(g, JsonArray(r->cameras()), [&] { PrintCameras(*r); });
}

int CameraGet(const CameraOptions& o, const Globals& g, Client& client) {
  return Emit(g, client.GetCamera(o.camera_id), PrintCamera);
}

int CameraDelete(const CameraOptions& o, const Globals& g, Client& client) {
  auto r = client.DeleteCamera(o.camera_id);
  if (!r.ok()) return Fail(r.status());
  return Emit(g, *r, {{"camera_id", o.camera_id}}, [&] {
    Print("deleted camera {}: {} runs, {} samples, {} model versions\n", o.camera_id,
          r->runs_deleted(), r->samples_deleted(), r->versions_deleted());
  });
}

void AddCameraAdd(CLI::App& camera, Globals& g, const std::shared_ptr<CameraOptions>& o) {
  auto* add = camera.add_subcommand("add", "register a camera");
  add->add_option("id", o->camera_id, "camera id, [A-Za-z0-9._-]{1,64}")->required();
  add->add_option("--cell", o->cell_id, "robot cell id");
  add->add_option("--description", o->description, "free text");
  add->add_option("--ranges", o->ranges,
                  "light-range boundaries in lux, e.g. 100,200 (default)");
  add->add_flag("--single-range", o->single_range, "one light range for all lux");
  add->add_option("--min-samples", o->min_samples,
                  "minimum samples per range (default 8, at least 6)");
  add->add_option("--intrinsics", o->intrinsics_file,
                  "OpenCV calibration YAML: the camera sends frames");
  add->add_option("--dictionary", o->dictionary, "marker dictionary")
      ->capture_default_str();
  add->add_option("--marker-mm", o->marker_mm, "marker side length, mm");
  add->add_option("--marker-id", o->marker_ids,
                  "marker id to track (repeat; default: any)");
  OnParsed(add, g, [o, &g](Client& c) { return CameraAdd(*o, g, c); });
}

}  // namespace

void AddCameraCommands(CLI::App& app, Globals& g) {
  auto o = std::make_shared<CameraOptions>();
  auto* camera = app.add_subcommand(
      "camera", "register, list, show and delete cameras; their extrinsics");
  camera->require_subcommand(1);
  AddCameraAdd(*camera, g, o);
  auto* list = camera->add_subcommand("list", "list cameras");
  list->add_option("--cell", o->cell_id, "only this cell's cameras");
  OnParsed(list, g, [o, &g](Client& c) { return CameraList(*o, g, c); });
  auto* get = camera->add_subcommand("get", "show a camera");
  get->add_option("id", o->camera_id)->required();
  OnParsed(get, g, [o, &g](Client& c) { return CameraGet(*o, g, c); });
  auto* del =
      camera->add_subcommand("delete", "delete a camera with its runs and models");
  del->add_option("id", o->camera_id)->required();
  OnParsed(del, g, [o, &g](Client& c) { return CameraDelete(*o, g, c); });
  AddExtrinsicsCommand(*camera, g);
}

}  // namespace luxpose::cli
