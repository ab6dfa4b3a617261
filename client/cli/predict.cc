// predict, detect: corrections of one measurement or frame, and the markers of a frame.
#include <algorithm>
#include <cmath>
#include <iostream>
#include <memory>
#include <utility>
#include <vector>

#include "client/answer_json.h"
#include "client/cli/commands.h"
#include "client/text_output.h"
#include "formats/frame_manifest.h"
#include "formats/run_csv.h"
#include "model/interval.h"
#include "wire/sample.h"

namespace luxpose::cli {
namespace {

using nlohmann::json;

struct PredictOptions {
  std::string camera_id;
  double x = 0, y = 0, z = 0, lux = 0;
  std::string frame;
  int64_t version = 0;
  std::string alias;
  bool allow_extrapolation = false;
  double confidence = 0;
  // Whether --x, --y, --z were given (predict takes them or --frame).
  bool has_pose = false;
};

// Which camera and version answer, and how: the same on a pose and on a frame request.
template <typename Request>
void SetAnswering(const PredictOptions& o, Request* req) {
  req->set_camera_id(o.camera_id);
  req->set_version(o.version);
  req->set_alias(o.alias);
  req->set_allow_extrapolation(o.allow_extrapolation);
  req->set_confidence(o.confidence);
}

int PredictFrame(const PredictOptions& o, const Globals& g, Client& client) {
  if (o.has_pose) return Fail(InvalidArgument("--frame excludes --x, --y and --z"));
  auto frame = FrameFromFile(o.frame);
  if (!frame.ok()) return Fail(frame.status());
  v1::FramePredictRequest req;
  SetAnswering(o, &req);
  *req.mutable_frame() = std::move(frame).value();
  req.set_lux(o.lux);
  auto r = client.PredictFrame(req);
  if (!r.ok()) return Fail(r.status());
  // Not found: the JSON answer still, and no text but the error.
  Emit(g, *r, [&] {
    if (r->found()) PrintFramePrediction(*r);
  });
  if (!r->found()) {
    std::cerr << "error: no tracked marker found in " << o.frame << " ("
              << r->rejected_candidates() << " candidates rejected)\n";
    return 1;
  }
  return 0;
}

int Predict(const PredictOptions& o, const Globals& g, Client& client) {
  if (!o.frame.empty()) return PredictFrame(o, g, client);
  if (!o.has_pose)
    return Fail(InvalidArgument("give --x, --y and --z, or --frame IMAGE"));
  v1::PredictRequest req;
  SetAnswering(o, &req);
  wire::ToProto(Measurement{o.x, o.y, o.z, o.lux}, req.mutable_measurement());
  return Emit(g, client.Predict(req), PrintPrediction);
}

struct DetectOptions {
  std::string camera_id;
  std::string frame;
};

int Detect(const DetectOptions& o, const Globals& g, Client& client) {
  auto frame = FrameFromFile(o.frame);
  if (!frame.ok()) return Fail(frame.status());
  auto r = client.Detect(o.camera_id, *frame);
  if (!r.ok()) return Fail(r.status());
  // The markers' array only, as before DetectResponse had more (docs/api.md).
  return Emit(g, ToJson(*r)["markers"], [&] { PrintDetections(*r); });
}

void AddPredict(CLI::App& app, Globals& g) {
  auto o = std::make_shared<PredictOptions>();
  auto* predict = app.add_subcommand("predict", "correct one measurement");
  predict->add_option("id", o->camera_id)->required();
  auto* px = predict->add_option("--x", o->x, "measured x (mm)");
  auto* py = predict->add_option("--y", o->y, "measured y (mm)");
  auto* pz = predict->add_option("--z", o->z, "measured z (mm)");
  predict->add_option("--frame", o->frame, "an image (PNG/JPEG) instead of --x --y --z");
  predict->callback([o, &g, px, py, pz] {
    o->has_pose = px->count() + py->count() + pz->count() > 0;
    if (o->has_pose && px->count() * py->count() * pz->count() == 0) {
      throw CLI::ValidationError("--x, --y and --z go together");
    }
    g.action = [o, &g](Client& c) { return Predict(*o, g, c); };
  });
  predict->add_option("--lux", o->lux, "light at the marker (lux)")->required();
  predict->add_option("--version", o->version, "model version (default: production)");
  predict->add_option("--alias", o->alias,
                      "the version an alias points at (staging, ...)");
  predict->add_flag("--allow-extrapolation", o->allow_extrapolation,
                    "answer outside the trained span (flagged)");
  predict->add_option("--confidence", o->confidence,
                      "confidence of the z interval, in (0, 1) (default 0.95)");
  predict->add_flag("--json", g.json, "print exactly one JSON document");
}

void AddDetect(CLI::App& app, Globals& g) {
  auto o = std::make_shared<DetectOptions>();
  auto* detect =
      app.add_subcommand("detect", "find the markers in a frame, with their poses");
  detect->add_option("id", o->camera_id)->required();
  detect->add_option("--frame", o->frame, "an image (PNG/JPEG)")->required();
  OnParsed(detect, g, [o, &g](Client& c) { return Detect(*o, g, c); });
}

}  // namespace

void AddPredictCommands(CLI::App& app, Globals& g) {
  AddPredict(app, g);
  AddDetect(app, g);
}

}  // namespace luxpose::cli
