// luxposectl: the command-line client of luxpose, on top of luxpose::Client.
//
// Every command takes --json and then prints exactly one JSON document on stdout. Any
// error exits non-zero with the server's status code and message on stderr.
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "client/client.h"
#include "client/csv.h"
#include "client/json_output.h"
#include "client/report.h"
#include "client/report_document.h"
#include "client/run_csv.h"
#include "model/features.h"
#include "model/light_ranges.h"
#include "vision/intrinsics_yaml.h"

namespace luxpose {
namespace {

using nlohmann::json;

struct Options {
  std::string server = "127.0.0.1:50051";
  std::string token;
  std::string tls_ca, tls_cert, tls_key;  // paths
  std::string tls_server_name;
  bool json = false;
  int timeout_ms = 30'000;

  std::string camera_id;
  std::string cell_id;
  std::string description;
  std::string ranges;
  bool single_range = false;
  uint32_t min_samples = 0;

  std::string file;
  std::string note;
  bool skip_invalid = false;
  int64_t run_id = 0;
  std::string run_ids;

  int64_t version = 0;
  int64_t other_version = 0;
  std::string alias;
  bool activate = false;
  std::string out_file;
  double x = 0, y = 0, z = 0, lux = 0;
  bool allow_extrapolation = false;
  size_t every = 1;
  std::string method;
  std::string features;
  double confidence = 0;

  std::string intrinsics_file;
  std::string dictionary = "DICT_6X6_250";
  double marker_mm = 0;
  std::vector<int> marker_ids;
  std::string frame;
  std::string frames_dir;
  int drop_first = 0;
  // Whether --x, --y, --z were given (predict takes them or --frame).
  bool has_pose = false;
};

int Fail(const Status& s) {
  std::cerr << "error: " << s.ToString() << "\n";
  return 1;
}

void PrintJson(const json& j) { std::cout << j.dump(2) << "\n"; }

std::string Hi(double v) {
  return std::isinf(v) ? "inf" : (std::ostringstream() << v).str();
}

class Cli {
 public:
  explicit Cli(const Options& o) : o_(o), client_(ClientOptionsOf(o)) {}

  // The client's options, with the TLS files read (a file that cannot be read ends the
  // program).
  static ClientOptions ClientOptionsOf(const Options& o) {
    ClientOptions c(o.server, std::chrono::milliseconds(o.timeout_ms), o.token);
    auto pem = [](const std::string& path) -> std::string {
      if (path.empty()) return "";
      auto text = ReadFile(path);
      if (!text.ok()) {
        std::cerr << "error: " << text.status().ToString() << "\n";
        std::exit(1);
      }
      return *text;
    };
    c.tls_ca = pem(o.tls_ca);
    c.tls_cert = pem(o.tls_cert);
    c.tls_key = pem(o.tls_key);
    c.tls_server_name = o.tls_server_name;
    return c;
  }

  int CameraAdd() {
    v1::RegisterCameraRequest req;
    v1::Camera* c = req.mutable_camera();
    c->set_id(o_.camera_id);
    c->set_cell_id(o_.cell_id);
    c->set_description(o_.description);
    c->set_min_samples_per_range(o_.min_samples);
    req.set_single_range(o_.single_range);
    auto b = ParseBoundaries(o_.ranges);
    if (!b.ok()) return Fail(b.status());
    for (double v : *b) c->add_boundaries_lux(v);
    if (!o_.intrinsics_file.empty()) {
      auto in = vision::ReadIntrinsicsYaml(o_.intrinsics_file);
      if (!in.ok()) return Fail(in.status());
      if (o_.marker_mm <= 0) {
        return Fail(
            InvalidArgument("--marker-mm is required with --intrinsics: the marker's "
                            "side length in mm sets the scale of every pose"));
      }
      v1::Intrinsics* i = c->mutable_intrinsics();
      i->set_fx(in->fx);
      i->set_fy(in->fy);
      i->set_cx(in->cx);
      i->set_cy(in->cy);
      i->set_k1(in->k1);
      i->set_k2(in->k2);
      i->set_p1(in->p1);
      i->set_p2(in->p2);
      i->set_k3(in->k3);
      i->set_width(in->width);
      i->set_height(in->height);
      c->mutable_marker()->set_dictionary(o_.dictionary);
      c->mutable_marker()->set_side_mm(o_.marker_mm);
      for (int id : o_.marker_ids) c->mutable_marker()->add_marker_ids(id);
    } else if (o_.marker_mm > 0 || !o_.marker_ids.empty()) {
      return Fail(
          InvalidArgument("--marker-mm and --marker-id need --intrinsics FILE.yml"));
    }
    auto r = client_.RegisterCamera(req);
    if (!r.ok()) return Fail(r.status());
    if (o_.json) return PrintJson(ToJson(*r)), 0;
    std::printf(
        "registered camera %s (cell '%s'), light ranges %s lux, min %u samples per "
        "range\n",
        r->id().c_str(), r->cell_id().c_str(),
        BoundariesText(r->boundaries_lux()).c_str(), r->min_samples_per_range());
    return 0;
  }

  int CameraList() {
    auto r = client_.ListCameras(o_.cell_id);
    if (!r.ok()) return Fail(r.status());
    if (o_.json) {
      json out = json::array();
      for (const auto& c : r->cameras()) out.push_back(ToJson(c));
      return PrintJson(out), 0;
    }
    std::printf("%-24s %-16s %-16s %8s\n", "camera", "cell", "ranges (lux)", "serving");
    for (const auto& c : r->cameras()) {
      std::printf("%-24s %-16s %-16s %8s\n", c.id().c_str(), c.cell_id().c_str(),
                  BoundariesText(c.boundaries_lux()).c_str(),
                  c.serving_version()
                      ? ("v" + std::to_string(c.serving_version())).c_str()
                      : "-");
    }
    return 0;
  }

  int CameraGet() {
    auto r = client_.GetCamera(o_.camera_id);
    if (!r.ok()) return Fail(r.status());
    if (o_.json) return PrintJson(ToJson(*r)), 0;
    std::printf(
        "camera %s\n  cell: %s\n  description: %s\n  light ranges: %s lux\n"
        "  min samples per range: %u\n  serving version: %lld\n",
        r->id().c_str(), r->cell_id().c_str(), r->description().c_str(),
        BoundariesText(r->boundaries_lux()).c_str(), r->min_samples_per_range(),
        static_cast<long long>(r->serving_version()));
    return 0;
  }

  int CameraDelete() {
    auto r = client_.DeleteCamera(o_.camera_id);
    if (!r.ok()) return Fail(r.status());
    if (o_.json) {
      return PrintJson({{"camera_id", o_.camera_id},
                        {"runs_deleted", r->runs_deleted()},
                        {"samples_deleted", r->samples_deleted()},
                        {"versions_deleted", r->versions_deleted()}}),
             0;
    }
    std::printf("deleted camera %s: %lld runs, %lld samples, %lld model versions\n",
                o_.camera_id.c_str(), static_cast<long long>(r->runs_deleted()),
                static_cast<long long>(r->samples_deleted()),
                static_cast<long long>(r->versions_deleted()));
    return 0;
  }

  int Upload() {
    if (o_.file.empty() == o_.frames_dir.empty()) {
      return Fail(InvalidArgument("give either a CSV file of poses or --frames DIR"));
    }
    v1::RunHeader header;
    header.set_camera_id(o_.camera_id);
    header.set_note(o_.note);
    header.set_skip_invalid(o_.skip_invalid);
    Result<v1::UploadRunResponse> r = InvalidArgument("");
    if (!o_.frames_dir.empty()) {
      auto stops = ReadFrameManifest(o_.frames_dir);
      if (!stops.ok()) return Fail(stops.status());
      header.set_source_file(std::filesystem::path(o_.frames_dir).filename().string() +
                             "/manifest.csv");
      header.set_drop_first_frames(o_.drop_first);
      r = client_.UploadFrameRun(header, *stops);
    } else {
      auto samples = ReadRunCsv(o_.file);
      if (!samples.ok()) {
        return Fail(
            Status(samples.status().code(), o_.file + ": " + samples.status().message()));
      }
      header.set_source_file(std::filesystem::path(o_.file).filename().string());
      r = client_.UploadRun(header, *samples);
    }
    if (!r.ok()) return Fail(r.status());
    if (o_.json) return PrintJson(ToJson(*r)), 0;
    std::printf("stored run %lld for camera %s: %lld samples accepted, %lld rejected\n",
                static_cast<long long>(r->run_id()), o_.camera_id.c_str(),
                static_cast<long long>(r->accepted()),
                static_cast<long long>(r->rejected()));
    for (const auto& e : r->errors()) {
      std::printf("  sample %lld %s: %s\n", static_cast<long long>(e.row()),
                  e.field().c_str(), e.reason().c_str());
    }
    if (r->detections_size() > 0) {
      double spread = 0, found = 0, used = 0;
      for (const auto& d : r->detections()) {
        spread += d.z_spread_mm();
        found += d.frames_found();
        used += d.frames_used();
      }
      std::printf(
          "  measured from frames: %d stops, marker found in %.0f of %.0f frames used, "
          "mean z spread %.3f mm\n",
          r->detections_size(), found, used, spread / r->detections_size());
    }
    return 0;
  }

  int Runs() {
    auto r = client_.ListRuns(o_.camera_id);
    if (!r.ok()) return Fail(r.status());
    if (o_.json) {
      json out = json::array();
      for (const auto& run : r->runs()) out.push_back(ToJson(run));
      return PrintJson(out), 0;
    }
    std::printf("%6s %8s %15s %21s  %s\n", "run", "samples", "lux", "measured z (mm)",
                "source");
    for (const auto& run : r->runs()) {
      std::printf("%6lld %8lld %7.1f..%-6.1f %9.1f..%-9.1f  %s %s\n",
                  static_cast<long long>(run.id()), static_cast<long long>(run.samples()),
                  run.lux_min(), run.lux_max(), run.measured_z_min_mm(),
                  run.measured_z_max_mm(), run.source_file().c_str(), run.note().c_str());
    }
    return 0;
  }

  int DeleteRun() {
    auto r = client_.DeleteRun(o_.camera_id, o_.run_id);
    if (!r.ok()) return Fail(r.status());
    if (o_.json)
      return PrintJson(
                 {{"run_id", o_.run_id}, {"samples_deleted", r->samples_deleted()}}),
             0;
    std::printf("deleted run %lld of camera %s (%lld samples)\n",
                static_cast<long long>(o_.run_id), o_.camera_id.c_str(),
                static_cast<long long>(r->samples_deleted()));
    return 0;
  }

  int Train() {
    v1::TrainRequest req;
    req.set_camera_id(o_.camera_id);
    req.set_activate(o_.activate);
    if (!o_.run_ids.empty()) {
      std::stringstream in(o_.run_ids);
      std::string item;
      while (std::getline(in, item, ',')) {
        char* end = nullptr;
        long long id = std::strtoll(item.c_str(), &end, 10);
        if (item.empty() || *end != '\0') {
          return Fail(InvalidArgument("--runs: '" + item +
                                      "' is not a run id; accepted: ids such as 1,3"));
        }
        req.add_run_ids(id);
      }
    }
    if (o_.single_range && !o_.ranges.empty()) {
      return Fail(InvalidArgument("--single-range and --ranges exclude each other"));
    }
    if (o_.single_range || !o_.ranges.empty()) {
      auto b = ParseBoundaries(o_.ranges);
      if (!b.ok()) return Fail(b.status());
      auto* override_ranges = req.mutable_boundaries();
      for (double v : *b) override_ranges->add_boundaries_lux(v);
    }
    req.set_method(o_.method);
    if (!o_.features.empty()) {
      auto f = FeatureSet::Parse(o_.features);
      if (!f.ok()) return Fail(f.status());
      for (const std::string& n : f->Names()) req.add_features(n);
    }
    req.set_confidence(o_.confidence);
    auto r = client_.Train(req);
    if (!r.ok()) return Fail(r.status());
    if (o_.json) return PrintJson(ToJson(*r)), 0;
    PrintModel(*r);
    return 0;
  }

  int Models() {
    if (o_.version > 0) {
      auto r = client_.GetModel(o_.camera_id, o_.version);
      if (!r.ok()) return Fail(r.status());
      if (o_.json) return PrintJson(ToJson(*r)), 0;
      PrintModel(*r);
      return 0;
    }
    auto r = client_.ListModels(o_.camera_id);
    if (!r.ok()) return Fail(r.status());
    if (o_.json) {
      json out = json::array();
      for (const auto& m : r->versions()) out.push_back(ToJson(m));
      return PrintJson(out), 0;
    }
    std::printf("%8s %8s %-14s %12s %12s %14s %14s  %s\n", "version", "samples",
                "ranges (lux)", "raw MAE mm", "ranged MAE", "held-out simple",
                "held-out ranged", "aliases");
    for (const auto& m : r->versions()) {
      std::string aliases;
      for (const auto& a : m.aliases()) aliases += (aliases.empty() ? "" : ",") + a;
      std::printf("%8lld %8lld %-14s %12.3f %12.3f %14.3f %14.3f  %s\n",
                  static_cast<long long>(m.version()),
                  static_cast<long long>(m.sample_count()),
                  BoundariesText(m.boundaries_lux()).c_str(), m.raw().mae_mm(),
                  m.ranged().mae_mm(), m.holdout().simple().mae_mm(),
                  m.holdout().ranged().mae_mm(), aliases.c_str());
    }
    return 0;
  }

  int ModelsShow() {
    auto r = client_.GetModel(o_.camera_id, o_.version);
    if (!r.ok()) return Fail(r.status());
    if (o_.json) return PrintJson(ToJson(*r)), 0;
    PrintModel(*r);
    return 0;
  }

  // Two versions' figures side by side.
  int ModelsDiff() {
    auto a = client_.GetModel(o_.camera_id, o_.version);
    if (!a.ok()) return Fail(a.status());
    auto b = client_.GetModel(o_.camera_id, o_.other_version);
    if (!b.ok()) return Fail(b.status());
    struct Row {
      const char* name;
      double a, b;
    };
    std::vector<Row> rows = {
        {"samples", double(a->sample_count()), double(b->sample_count())},
        {"light ranges", double(a->ranges_size()), double(b->ranges_size())},
        {"raw MAE mm", a->raw().mae_mm(), b->raw().mae_mm()},
        {"per-range MAE mm", a->ranged().mae_mm(), b->ranged().mae_mm()},
        {"per-range R2", a->ranged().r2(), b->ranged().r2()},
        {"simple MAE mm", a->simple().figures().mae_mm(), b->simple().figures().mae_mm()},
        {"held-out per-range MAE mm", a->holdout().ranged().mae_mm(),
         b->holdout().ranged().mae_mm()},
        {"held-out simple MAE mm", a->holdout().simple().mae_mm(),
         b->holdout().simple().mae_mm()},
    };
    if (o_.json) {
      json figures = json::object();
      for (const Row& r : rows)
        figures[r.name] = {{"a", r.a}, {"b", r.b}, {"delta", r.b - r.a}};
      return PrintJson({{"a", ToJson(*a)}, {"b", ToJson(*b)}, {"figures", figures}}), 0;
    }
    std::printf("camera %s  %-28s %12s %12s %12s\n", o_.camera_id.c_str(), "",
                ("v" + std::to_string(a->version())).c_str(),
                ("v" + std::to_string(b->version())).c_str(), "change");
    std::printf("  %-38s %12s %12s\n", "light ranges (lux)",
                BoundariesText(a->boundaries_lux()).c_str(),
                BoundariesText(b->boundaries_lux()).c_str());
    for (const Row& r : rows) {
      std::printf("  %-38s %12.4g %12.4g %+12.4g\n", r.name, r.a, r.b, r.b - r.a);
    }
    return 0;
  }

  int ModelsDelete() {
    Status s = client_.DeleteModel(o_.camera_id, o_.version);
    if (!s.ok()) return Fail(s);
    if (o_.json)
      return PrintJson({{"camera_id", o_.camera_id}, {"deleted", o_.version}}), 0;
    std::printf("deleted version %lld of camera %s\n", static_cast<long long>(o_.version),
                o_.camera_id.c_str());
    return 0;
  }

  int PrintAliasState(const Result<v1::AliasState>& r) {
    if (!r.ok()) return Fail(r.status());
    if (o_.json) {
      return PrintJson({{"camera_id", r->camera_id()},
                        {"alias", r->alias()},
                        {"version", r->version()},
                        {"previous_version", r->previous_version()}}),
             0;
    }
    std::printf("camera %s: %s -> version %lld (was %lld)\n", r->camera_id().c_str(),
                r->alias().c_str(), static_cast<long long>(r->version()),
                static_cast<long long>(r->previous_version()));
    return 0;
  }

  int ModelsActivate() {
    return PrintAliasState(client_.ActivateModel(o_.camera_id, o_.version, o_.alias));
  }
  int ModelsRollback() {
    return PrintAliasState(client_.RollbackModel(o_.camera_id, o_.alias));
  }

  int ModelsExport() {
    auto r = client_.GetModel(o_.camera_id, o_.version);
    if (!r.ok()) return Fail(r.status());
    std::ofstream out(o_.out_file, std::ios::binary | std::ios::trunc);
    out << ModelToJson(*r);
    out.close();
    if (!out)
      return Fail(Status(Code::kUnavailable, "cannot write '" + o_.out_file + "'"));
    if (o_.json) return PrintJson({{"file", o_.out_file}, {"version", r->version()}}), 0;
    std::printf("exported version %lld of camera %s to %s\n",
                static_cast<long long>(r->version()), o_.camera_id.c_str(),
                o_.out_file.c_str());
    return 0;
  }

  int ModelsImport() {
    auto text = ReadFile(o_.file);
    if (!text.ok()) return Fail(text.status());
    auto model = ModelFromJson(*text);
    if (!model.ok())
      return Fail(
          Status(model.status().code(), o_.file + ": " + model.status().message()));
    auto r = client_.ImportModel(o_.camera_id, *model, o_.activate);
    if (!r.ok()) return Fail(r.status());
    if (o_.json) return PrintJson(ToJson(*r)), 0;
    std::printf(
        "imported %s as version %lld of camera %s (trained as version %lld of %s)\n",
        o_.file.c_str(), static_cast<long long>(r->version()), o_.camera_id.c_str(),
        static_cast<long long>(r->origin().version()), r->origin().camera_id().c_str());
    return 0;
  }

  int Predict() {
    if (!o_.frame.empty()) return PredictFrame();
    if (!o_.has_pose)
      return Fail(InvalidArgument("give --x, --y and --z, or --frame IMAGE"));
    v1::PredictRequest req;
    req.set_camera_id(o_.camera_id);
    req.set_version(o_.version);
    req.set_alias(o_.alias);
    req.set_allow_extrapolation(o_.allow_extrapolation);
    req.set_confidence(o_.confidence);
    auto* m = req.mutable_measurement();
    m->set_x_mm(o_.x);
    m->set_y_mm(o_.y);
    m->set_z_mm(o_.z);
    m->set_lux(o_.lux);
    auto r = client_.Predict(req);
    if (!r.ok()) return Fail(r.status());
    if (o_.json) return PrintJson(ToJson(*r)), 0;
    std::printf(
        "corrected z %.3f mm (measured %.3f mm), x %.3f y %.3f mm; light range #%d "
        "[%g, %s) lux, version %lld%s\n",
        r->z_mm(), r->measured().z_mm(), r->x_mm(), r->y_mm(), r->range() + 1,
        r->range_lux_lo(), Hi(r->range_lux_hi()).c_str(),
        static_cast<long long>(r->version()), r->extrapolated() ? " (extrapolated)" : "");
    PrintInterval(*r);
    if (!r->x_corrected() || !r->y_corrected()) {
      std::printf(
          "  %s passed through as measured (the version's runs did not move it)\n",
          !r->x_corrected() && !r->y_corrected() ? "x and y"
          : !r->x_corrected()                    ? "x"
                                                 : "y");
    }
    return 0;
  }

  // Predicts every `every`-th row of a CSV run, or stop of a frames folder, and sets the
  // answers beside the truth.
  int Evaluate() {
    if (o_.file.empty() == o_.frames_dir.empty()) {
      return Fail(InvalidArgument("give either a CSV file of poses or --frames DIR"));
    }
    std::vector<std::pair<v1::Prediction, double>> rows;  // answer, true z
    Status st = o_.frames_dir.empty() ? EvaluatePoses(rows) : EvaluateFrames(rows);
    if (!st.ok()) return Fail(st);
    double raw_sum = 0, corrected_sum = 0;
    json out = json::array();
    if (!o_.json) {
      std::printf("%7s %6s %12s %12s %10s %10s %8s\n", "lux", "range", "measured z",
                  "corrected z", "true z", "error mm", "version");
    }
    for (const auto& [p, true_z] : rows) {
      double err = p.z_mm() - true_z;
      raw_sum += std::abs(p.measured().z_mm() - true_z);
      corrected_sum += std::abs(err);
      if (o_.json) {
        json j = ToJson(p);
        j["true_z_mm"] = true_z;
        j["error_mm"] = err;
        out.push_back(std::move(j));
      } else {
        std::printf("%7.1f %6s %12.3f %12.3f %10.3f %+10.3f %8lld\n", p.measured().lux(),
                    ("#" + std::to_string(p.range() + 1)).c_str(), p.measured().z_mm(),
                    p.z_mm(), true_z, err, static_cast<long long>(p.version()));
      }
    }
    double n = std::max<double>(1, rows.size());
    if (o_.json) {
      return PrintJson({{"predictions", out},
                        {"raw_mae_mm", raw_sum / n},
                        {"corrected_mae_mm", corrected_sum / n},
                        {"frames_without_marker", missing_}}),
             0;
    }
    for (const auto& f : missing_)
      std::printf("no tracked marker found in %s\n", f.c_str());
    std::printf("mean |z error| over these %zu rows: raw %.3f mm -> corrected %.3f mm\n",
                rows.size(), raw_sum / n, corrected_sum / n);
    return 0;
  }

  Status EvaluatePoses(std::vector<std::pair<v1::Prediction, double>>& rows) {
    auto samples = ReadRunCsv(o_.file);
    if (!samples.ok()) {
      return Status(samples.status().code(), o_.file + ": " + samples.status().message());
    }
    v1::PredictBatchRequest req;
    req.set_camera_id(o_.camera_id);
    req.set_version(o_.version);
    req.set_allow_extrapolation(o_.allow_extrapolation);
    std::vector<double> truth;
    for (size_t i = 0; i < samples->size(); i += std::max<size_t>(1, o_.every)) {
      const Sample& s = (*samples)[i];
      truth.push_back(s.true_z_mm);
      auto* m = req.add_measurements();
      m->set_x_mm(s.measured.x_mm);
      m->set_y_mm(s.measured.y_mm);
      m->set_z_mm(s.measured.z_mm);
      m->set_lux(s.measured.lux);
    }
    auto r = client_.PredictBatch(req);
    if (!r.ok()) return r.status();
    for (size_t i = 0; i < truth.size(); ++i) {
      rows.emplace_back(r->predictions(static_cast<int>(i)), truth[i]);
    }
    return Status::Ok();
  }

  // The last frame of each stop (the one autofocus had longest to settle on).
  Status EvaluateFrames(std::vector<std::pair<v1::Prediction, double>>& rows) {
    auto stops = ReadFrameManifest(o_.frames_dir);
    if (!stops.ok()) return stops.status();
    for (size_t i = 0; i < stops->size(); i += std::max<size_t>(1, o_.every)) {
      const FrameStop& stop = (*stops)[i];
      auto frame = FrameFromFile(stop.frame_paths.back());
      if (!frame.ok()) return frame.status();
      v1::FramePredictRequest req;
      req.set_camera_id(o_.camera_id);
      *req.mutable_frame() = std::move(frame).value();
      req.set_lux(stop.truth.measured.lux);
      req.set_version(o_.version);
      req.set_allow_extrapolation(o_.allow_extrapolation);
      auto r = client_.PredictFrame(req);
      if (!r.ok()) {
        return Status(r.status().code(),
                      stop.frame_paths.back() + ": " + r.status().message());
      }
      if (!r->found()) {
        missing_.push_back(stop.frame_paths.back());
        continue;
      }
      rows.emplace_back(r->markers(0).prediction(), stop.truth.true_z_mm);
    }
    return Status::Ok();
  }

  static void PrintInterval(const v1::Prediction& p) {
    if (p.confidence() > 0) {
      std::printf("  %.0f%% interval: z in [%.3f, %.3f] mm\n", 100 * p.confidence(),
                  p.z_lo_mm(), p.z_hi_mm());
    }
  }

  int PredictFrame() {
    if (o_.has_pose) return Fail(InvalidArgument("--frame excludes --x, --y and --z"));
    auto frame = FrameFromFile(o_.frame);
    if (!frame.ok()) return Fail(frame.status());
    v1::FramePredictRequest req;
    req.set_camera_id(o_.camera_id);
    *req.mutable_frame() = std::move(frame).value();
    req.set_lux(o_.lux);
    req.set_version(o_.version);
    req.set_alias(o_.alias);
    req.set_allow_extrapolation(o_.allow_extrapolation);
    req.set_confidence(o_.confidence);
    auto r = client_.PredictFrame(req);
    if (!r.ok()) return Fail(r.status());
    if (o_.json) PrintJson(ToJson(*r));
    if (!r->found()) {
      std::cerr << "error: no tracked marker found in " << o_.frame << " ("
                << r->rejected_candidates() << " candidates rejected)\n";
      return 1;
    }
    if (o_.json) return 0;
    for (const auto& m : r->markers()) {
      const auto& p = m.prediction();
      std::printf(
          "marker %d: corrected z %.3f mm (measured %.3f mm), x %.3f y %.3f mm; light "
          "range #%d, version %lld%s\n",
          m.detection().id(), p.z_mm(), p.measured().z_mm(), p.x_mm(), p.y_mm(),
          p.range() + 1, static_cast<long long>(p.version()),
          p.extrapolated() ? " (extrapolated)" : "");
      PrintInterval(p);
    }
    return 0;
  }

  int Detect() {
    auto frame = FrameFromFile(o_.frame);
    if (!frame.ok()) return Fail(frame.status());
    auto r = client_.Detect(o_.camera_id, *frame);
    if (!r.ok()) return Fail(r.status());
    if (o_.json) {
      PrintJson(ToJson(*r)["markers"]);
      return 0;
    }
    std::printf("%d marker(s), tracked marker %s, %d candidates rejected, %.1f ms\n",
                r->markers_size(), r->found() ? "found" : "NOT found",
                r->rejected_candidates(), r->detect_ms());
    if (r->markers_size() > 0) {
      std::printf("  %4s %7s %9s %9s %9s %10s %9s %8s\n", "id", "tracked", "x mm", "y mm",
                  "z mm", "reproj px", "ambiguity", "side px");
    }
    for (const auto& m : r->markers()) {
      std::printf("  %4d %7s %9.2f %9.2f %9.2f %10.3f %9.3f %8.1f\n", m.id(),
                  m.tracked() ? "yes" : "no", m.x_mm(), m.y_mm(), m.z_mm(),
                  m.reprojection_px(), m.ambiguity(), m.side_px());
    }
    return 0;
  }

  int Report() {
    auto r = client_.GetReport(o_.camera_id, o_.version);
    if (!r.ok()) return Fail(r.status());
    std::string html = RenderReportHtml(ReportDocument(*r));
    std::ofstream out(o_.out_file, std::ios::binary | std::ios::trunc);
    out << html;
    out.close();
    if (!out) {
      return Fail(Status(Code::kUnavailable, "cannot write " + o_.out_file));
    }
    if (o_.json) {
      return PrintJson({{"camera_id", r->model().camera_id()},
                        {"version", r->model().version()},
                        {"out", o_.out_file},
                        {"bytes", html.size()},
                        {"samples", r->samples_size()}}),
             0;
    }
    std::printf("wrote %s: camera %s version %lld, %d samples, %zu bytes\n",
                o_.out_file.c_str(), r->model().camera_id().c_str(),
                static_cast<long long>(r->model().version()), r->samples_size(),
                html.size());
    return 0;
  }

  int Health() {
    auto r = client_.Health();
    if (!r.ok()) return Fail(r.status());
    if (o_.json) return PrintJson({{"status", *r}}), 0;
    std::printf("%s\n", r->c_str());
    return *r == "SERVING" ? 0 : 1;
  }

 private:
  template <typename Repeated>
  static std::string BoundariesText(const Repeated& b) {
    return b.empty() ? "(one range)"
                     : FormatBoundaries(std::vector<double>(b.begin(), b.end()));
  }

  static void PrintFitRow(const std::string& name, int64_t samples, const v1::Fit& f,
                          bool extra) {
    const auto& c = f.coef();
    std::printf("  %-22s %7lld %10.3f %9.4f %9.4f %9.5f %9.5f", name.c_str(),
                static_cast<long long>(samples), c.intercept(), c.x(), c.y(), c.z(),
                c.lux());
    if (extra) std::printf(" %11.4g %11.4g", c.z2(), c.lux_z());
    std::printf(" %7.4f %8.3f %8.3f\n", f.figures().r2(), f.figures().mae_mm(),
                f.figures().rmse_mm());
    if (!f.dropped_features().empty()) {
      std::string d;
      for (const auto& x : f.dropped_features()) d += (d.empty() ? "" : ", ") + x;
      std::printf("  %-22s constant, left out: %s\n", "", d.c_str());
    }
  }

  template <typename Repeated>
  static std::string Joined(const Repeated& names) {
    std::string s;
    for (const auto& n : names) s += (s.empty() ? "" : ",") + n;
    return s;
  }

  static void PrintModel(const v1::ModelVersion& m) {
    std::string runs;
    for (int64_t id : m.run_ids()) runs += (runs.empty() ? "" : ",") + std::to_string(id);
    std::printf(
        "camera %s: model version %lld, %lld samples from run(s) %s\n"
        "  serving: %s, light ranges %s lux, features %s\n",
        m.camera_id().c_str(), static_cast<long long>(m.version()),
        static_cast<long long>(m.sample_count()), runs.c_str(), m.method().c_str(),
        BoundariesText(m.boundaries_lux()).c_str(), Joined(m.features()).c_str());
    const bool extra = m.features_size() > 4;
    std::printf(
        "  true_z = intercept + x*measured_x + y*measured_y + z*measured_z + "
        "lux*lux%s\n",
        extra ? " + z2*measured_z^2 + lux_z*lux*measured_z" : "");
    std::printf("  %-22s %7s %10s %9s %9s %9s %9s", "model", "samples", "intercept", "x",
                "y", "z", "lux");
    if (extra) std::printf(" %11s %11s", "z2", "lux_z");
    std::printf(" %7s %8s %8s\n", "R2", "MAE mm", "RMSE mm");
    for (const auto& r : m.ranges()) {
      std::string name = "#" + std::to_string(r.index() + 1) + " [" +
                         (std::ostringstream() << r.lux_lo()).str() + ", " +
                         Hi(r.lux_hi()) + ") lux";
      if (r.has_fit()) {
        PrintFitRow(name, r.samples(), r.fit(), extra);
      } else {
        std::printf("  %-22s %7lld  skipped: %s\n", name.c_str(),
                    static_cast<long long>(r.samples()), r.skipped_reason().c_str());
      }
    }
    PrintFitRow("published simple", m.sample_count(), m.simple(), extra);
    const auto& h = m.holdout();
    std::printf(
        "  mean |z error| (mm)          in-sample   held-out   nested (%s, %d "
        "folds)\n",
        h.scheme().c_str(), h.folds());
    std::printf("    raw tracker               %9.3f   %9.3f\n", m.raw().mae_mm(),
                h.raw().mae_mm());
    std::printf("    published simple          %9.3f   %9.3f\n",
                m.simple().figures().mae_mm(), h.simple().mae_mm());
    std::printf("    %-26s%9.3f   %9.3f  %9.3f\n",
                ("served (" + m.method() + ")").c_str(), m.ranged().mae_mm(),
                h.ranged().mae_mm(), h.nested().mae_mm());
    std::printf("  served correction: %.2f%% below raw in-sample, %.2f%% held-out\n",
                m.ranged().reduction_pct(), h.ranged().reduction_pct());
    if (m.candidates_size() > 0) {
      std::printf("  candidates (MAE mm)   %-22s %-16s %9s %9s %9s\n", "features",
                  "boundaries lux", "in-sample", "held-out", "nested");
      for (const auto& c : m.candidates()) {
        std::string b = c.boundaries_lux().empty() ? "-" : "";
        for (double v : c.boundaries_lux())
          b += (b.empty() ? "" : ",") + (std::ostringstream() << v).str();
        std::printf("    %-19s %-22s %-16s %9.3f %9.3f %9.3f%s\n", c.method().c_str(),
                    Joined(c.features()).c_str(), b.c_str(), c.in_sample().mae_mm(),
                    c.holdout().mae_mm(), c.nested().mae_mm(),
                    c.served()   ? "  <- serves"
                    : c.chosen() ? "  (method's pick)"
                                 : "");
      }
      std::printf("  methods, choices redone in every fold (nested MAE mm):");
      for (const auto& s : m.methods())
        std::printf(" %s %.3f", s.method().c_str(), s.nested().mae_mm());
      std::printf("\n");
    }
    const auto& ic = m.interval();
    if (ic.count() > 0) {
      std::printf(
          "  %.0f%% prediction interval: held-out coverage %.1f%% of %lld samples\n",
          100 * ic.confidence(), 100 * ic.coverage(), static_cast<long long>(ic.count()));
    }
    for (const auto* l : {&m.lateral_x(), &m.lateral_y()}) {
      if (!l->note().empty()) std::printf("  %s\n", l->note().c_str());
    }
  }

  const Options& o_;
  Client client_;
  // Frames of `evaluate --frames` in which no tracked marker was found.
  std::vector<std::string> missing_;
};

}  // namespace
}  // namespace luxpose

int main(int argc, char** argv) {
  using luxpose::Cli;
  luxpose::Options o;
  if (const char* env = std::getenv("LUXPOSE_SERVER")) o.server = env;
  if (const char* env = std::getenv("LUXPOSE_TOKEN")) o.token = env;

  CLI::App app{"luxposectl: operate a luxpose server"};
  app.require_subcommand(1);
  app.fallthrough();  // global options may follow the subcommand
  app.add_option("--server", o.server, "server address (env LUXPOSE_SERVER)")
      ->capture_default_str();
  app.add_flag("--json", o.json, "print exactly one JSON document");
  app.add_option("--token", o.token, "bearer token (env LUXPOSE_TOKEN)");
  app.add_option("--tls-ca", o.tls_ca,
                 "PEM CA of the server's certificate: connect with TLS");
  app.add_option("--tls-cert", o.tls_cert, "PEM client certificate (mutual TLS)");
  app.add_option("--tls-key", o.tls_key, "PEM private key of --tls-cert");
  app.add_option("--tls-server-name", o.tls_server_name,
                 "name to check the server certificate against (default: the host)");
  app.add_option("--timeout-ms", o.timeout_ms, "deadline of each call")
      ->capture_default_str();
  std::function<int(Cli&)> action;
  auto on = [&](CLI::App* cmd, int (Cli::*fn)()) {
    cmd->add_flag("--json", o.json, "print exactly one JSON document");
    cmd->callback([&action, fn] { action = [fn](Cli& c) { return (c.*fn)(); }; });
  };

  auto* camera = app.add_subcommand("camera", "register, list, show and delete cameras");
  camera->require_subcommand(1);
  auto* add = camera->add_subcommand("add", "register a camera");
  add->add_option("id", o.camera_id, "camera id, [A-Za-z0-9._-]{1,64}")->required();
  add->add_option("--cell", o.cell_id, "robot cell id");
  add->add_option("--description", o.description, "free text");
  add->add_option("--ranges", o.ranges,
                  "light-range boundaries in lux, e.g. 100,200 (default)");
  add->add_flag("--single-range", o.single_range, "one light range for all lux");
  add->add_option("--min-samples", o.min_samples,
                  "minimum samples per range (default 8, at least 6)");
  add->add_option("--intrinsics", o.intrinsics_file,
                  "OpenCV calibration YAML: the camera sends frames");
  add->add_option("--dictionary", o.dictionary, "marker dictionary")
      ->capture_default_str();
  add->add_option("--marker-mm", o.marker_mm, "marker side length, mm");
  add->add_option("--marker-id", o.marker_ids,
                  "marker id to track (repeat; default: any)");
  on(add, &Cli::CameraAdd);
  auto* list = camera->add_subcommand("list", "list cameras");
  list->add_option("--cell", o.cell_id, "only this cell's cameras");
  on(list, &Cli::CameraList);
  auto* get = camera->add_subcommand("get", "show a camera");
  get->add_option("id", o.camera_id)->required();
  on(get, &Cli::CameraGet);
  auto* del =
      camera->add_subcommand("delete", "delete a camera with its runs and models");
  del->add_option("id", o.camera_id)->required();
  on(del, &Cli::CameraDelete);

  auto* upload = app.add_subcommand("upload", "upload a calibration run from CSV");
  upload->add_option("id", o.camera_id)->required();
  upload->add_option("file", o.file, "CSV with the columns of data/acteck_cw760.csv");
  upload->add_option("--frames", o.frames_dir, "folder of frames with manifest.csv");
  upload
      ->add_option("--drop-first", o.drop_first,
                   "frames to drop at the start of each stop")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  upload->add_flag("--skip-invalid", o.skip_invalid,
                   "drop invalid rows instead of rejecting the run");
  upload->add_option("--note", o.note, "note stored with the run");
  on(upload, &Cli::Upload);

  auto* runs = app.add_subcommand("runs", "list a camera's calibration runs");
  runs->add_option("id", o.camera_id)->required();
  on(runs, &Cli::Runs);
  auto* delete_run = app.add_subcommand("delete-run", "delete one calibration run");
  delete_run->add_option("id", o.camera_id)->required();
  delete_run->add_option("run", o.run_id)->required();
  on(delete_run, &Cli::DeleteRun);

  auto* train = app.add_subcommand("train", "train a new model version");
  train->add_option("id", o.camera_id)->required();
  train->add_option("--runs", o.run_ids, "run ids to train on, e.g. 1,3 (default: all)");
  train->add_option("--ranges", o.ranges,
                    "light-range boundaries for this training, e.g. 165,200");
  train->add_flag("--single-range", o.single_range, "train one range for all lux");
  train->add_option("--method", o.method,
                    "force the method: simple, fixed (the camera's ranges) or auto "
                    "(searched); default: the lowest nested held-out MAE");
  train->add_option("--features", o.features,
                    "force the features: x,y,z,lux plus any of z2,lux_z; default: "
                    "chosen by held-out MAE");
  train->add_option(
      "--confidence", o.confidence,
      "confidence whose held-out interval coverage to report (default 0.95)");
  train->add_flag("--activate", o.activate,
                  "make the new version production (the first version always is)");
  on(train, &Cli::Train);

  auto* report = app.add_subcommand(
      "report", "write a version's calibration report: one HTML file that works offline");
  report->add_option("id", o.camera_id)->required();
  report->add_option("--version", o.version, "model version (default: production)");
  report->add_option("--out", o.out_file, "the HTML file to write")->required();
  on(report, &Cli::Report);

  auto* models = app.add_subcommand(
      "models",
      "model versions and aliases: list, show, diff, delete, activate, rollback, "
      "export, import (`models ID` lists)");
  models->add_option("id", o.camera_id, "camera id (for `models ID`: list its versions)");
  models->add_option("--version", o.version,
                     "with `models ID`: show this version in full");
  models->add_flag("--json", o.json, "print exactly one JSON document");
  auto model_cmd = [&](const char* name, const char* help, int (Cli::*fn)()) {
    auto* cmd = models->add_subcommand(name, help);
    cmd->add_option("id", o.camera_id)->required();
    on(cmd, fn);
    return cmd;
  };
  model_cmd("list", "list a camera's versions with their figures and aliases",
            &Cli::Models);
  model_cmd("show", "one version in full", &Cli::ModelsShow)
      ->add_option("version", o.version)
      ->required();
  auto* diff = model_cmd("diff", "two versions' figures side by side", &Cli::ModelsDiff);
  diff->add_option("v1", o.version)->required();
  diff->add_option("v2", o.other_version)->required();
  model_cmd("delete", "delete a version no alias points at", &Cli::ModelsDelete)
      ->add_option("version", o.version)
      ->required();
  auto* activate =
      model_cmd("activate", "point an alias (default production) at a version",
                &Cli::ModelsActivate);
  activate->add_option("version", o.version)->required();
  activate->add_option("--alias", o.alias, "alias name (default: production)");
  model_cmd("rollback", "move an alias back to its previous version",
            &Cli::ModelsRollback)
      ->add_option("--alias", o.alias, "alias name (default: production)");
  auto* exp = model_cmd("export", "write a version to a JSON file", &Cli::ModelsExport);
  exp->add_option("version", o.version)->required();
  exp->add_option("--out", o.out_file, "JSON file to write")->required();
  auto* imp = model_cmd("import", "store a version from a JSON file as the next version",
                        &Cli::ModelsImport);
  imp->add_option("file", o.file, "JSON file written by `models export`")->required();
  imp->add_flag("--activate", o.activate, "make it production");
  models->callback([&] {
    if (!models->get_subcommands().empty()) return;
    if (o.camera_id.empty())
      throw CLI::RequiredError("models: a camera id or a subcommand");
    action = [](Cli& c) { return c.Models(); };
  });

  auto* predict = app.add_subcommand("predict", "correct one measurement");
  predict->add_option("id", o.camera_id)->required();
  auto* px = predict->add_option("--x", o.x, "measured x (mm)");
  auto* py = predict->add_option("--y", o.y, "measured y (mm)");
  auto* pz = predict->add_option("--z", o.z, "measured z (mm)");
  predict->add_option("--frame", o.frame, "an image (PNG/JPEG) instead of --x --y --z");
  predict->callback([&o, &action, px, py, pz] {
    o.has_pose = px->count() + py->count() + pz->count() > 0;
    if (o.has_pose && px->count() * py->count() * pz->count() == 0) {
      throw CLI::ValidationError("--x, --y and --z go together");
    }
    action = [](Cli& c) { return c.Predict(); };
  });
  predict->add_option("--lux", o.lux, "light at the marker (lux)")->required();
  predict->add_option("--version", o.version, "model version (default: production)");
  predict->add_option("--alias", o.alias,
                      "the version an alias points at (staging, ...)");
  predict->add_flag("--allow-extrapolation", o.allow_extrapolation,
                    "answer outside the trained span (flagged)");
  predict->add_option("--confidence", o.confidence,
                      "confidence of the z interval, in (0, 1) (default 0.95)");
  predict->add_flag("--json", o.json, "print exactly one JSON document");

  auto* evaluate =
      app.add_subcommand("evaluate", "predict the rows of a CSV run next to the truth");
  evaluate->add_option("id", o.camera_id)->required();
  evaluate->add_option("file", o.file, "CSV run of poses");
  evaluate->add_option("--frames", o.frames_dir, "folder of frames with manifest.csv");
  evaluate->add_option("--every", o.every, "every N-th row only")->capture_default_str();
  evaluate->add_option("--version", o.version,
                       "model version (default: the serving one)");
  evaluate->add_flag("--allow-extrapolation", o.allow_extrapolation,
                     "answer outside the trained span");
  on(evaluate, &Cli::Evaluate);

  auto* detect =
      app.add_subcommand("detect", "find the markers in a frame, with their poses");
  detect->add_option("id", o.camera_id)->required();
  detect->add_option("--frame", o.frame, "an image (PNG/JPEG)")->required();
  on(detect, &Cli::Detect);

  auto* health = app.add_subcommand("health", "gRPC health check of the server");
  on(health, &Cli::Health);

  CLI11_PARSE(app, argc, argv);
  Cli cli(o);
  return action(cli);
}
