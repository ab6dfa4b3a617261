// capture: a calibration run taken from a camera stop after stop, into a folder of
// frames with manifest.csv that `upload --frames` reads. Each stop is measured as the
// server will measure it before the next one (client/capture.h).
#include "client/capture.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <set>
#include <utility>
#include <vector>

#include "client/cli/commands.h"
#include "client/text_output.h"
#include "common/text.h"
#include "formats/plan_json.h"
#include "wire/camera.h"

namespace luxpose::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct CaptureOptions {
  std::string camera_id, device, out, plan;
  double z_from = NAN, z_to = NAN, z_step = NAN, x_mm = 0, y_mm = 0;
  int frames_per_stop = capture::kDefaultFramesPerStop;
  double lux = NAN;
  std::string lux_command;
  bool no_prompt = false, resume = false;
};

// One run to capture: the plan's run (or the flags'), its folder and its stops.
struct CaptureRun {
  PlannedRun rail;
  std::string dir;
  std::string name;  // "run 2/7" with a plan, else empty
  std::vector<Sample> stops;
  std::set<int> kept;  // already in the folder's manifest
  json taken = json::array();
};

// What every stop of a capture shares.
struct Session {
  const CaptureOptions& o;
  const Globals& g;
  vision::FrameSource& source;
  const vision::MarkerDetector& detector;
  // A recording's frames of the stops kept, skipped before the next stop taken.
  int frames_to_skip = 0;
};

// The most stops a run takes: frame names number them with four digits.
constexpr size_t kMaxStops = 10000;

Result<std::vector<CaptureRun>> RunsOf(const CaptureOptions& o) {
  std::vector<PlannedRun> rails;
  if (!o.plan.empty()) {
    LUXPOSE_ASSIGN_OR_RETURN(rails, ReadPlanRuns(o.plan));
    if (rails.empty()) {
      return InvalidArgument(
          "--plan " + o.plan +
          " has no runs: its workspace is covered, nothing to capture");
    }
  } else if (std::isnan(o.z_from) || std::isnan(o.z_to) || std::isnan(o.z_step)) {
    return InvalidArgument("give --plan PLAN.json, or --z-from, --z-to and --z-step");
  } else if (o.z_to < o.z_from) {
    return InvalidArgument("--z-to must not be below --z-from");
  } else {
    rails.push_back({o.x_mm, o.y_mm, o.z_from, o.z_to, o.z_step, 0, 0, ""});
  }
  std::vector<CaptureRun> runs;
  for (size_t k = 1; k <= rails.size(); ++k) {
    CaptureRun run{rails[k - 1], o.out, "", capture::StopsOf(rails[k - 1]), {}};
    if (run.stops.size() > kMaxStops)
      return InvalidArgument("a run of more than 10000 stops: give a larger --z-step");
    if (!o.plan.empty()) {
      run.dir = (fs::path(o.out) / PlanRunFolder(k, rails.size())).string();
      run.name = "run " + std::to_string(k) + "/" + std::to_string(rails.size());
    }
    runs.push_back(std::move(run));
  }
  return runs;
}

// With --resume, finds the stops the run's manifest holds. A manifest without --resume
// is refused: nothing written is ever overwritten.
Status Prepare(CaptureRun& run, bool resume) {
  if (fs::exists(fs::path(run.dir) / "manifest.csv") && !resume) {
    return AlreadyExists(run.dir +
                         " already holds a capture (manifest.csv): --resume continues "
                         "it, or give another --out");
  }
  LUXPOSE_ASSIGN_OR_RETURN(run.kept, capture::StopsInManifest(run.dir, run.stops));
  return Status::Ok();
}

// The camera's detector, with the intrinsics and marker registered on the server.
Result<std::shared_ptr<const vision::MarkerDetector>> DetectorOf(
    Client& client, const std::string& camera_id) {
  LUXPOSE_ASSIGN_OR_RETURN(auto camera, client.GetCamera(camera_id));
  auto vision = wire::VisionFromProto(camera);
  if (!vision) {
    return FailedPrecondition("camera '" + camera_id +
                              "' has no intrinsics and marker to find the marker with; "
                              "register it with camera add --intrinsics FILE.yml "
                              "--marker-mm MM");
  }
  return vision::MarkerDetector::Make(*vision);
}

// Shows `prompt` on stderr and reads a line; false at the end of the input.
bool AskLine(const std::string& prompt, std::string& line) {
  std::cerr << prompt << std::flush;
  return static_cast<bool>(std::getline(std::cin, line));
}

Status InputEnded(const std::string& label) {
  return Status(Code::kCancelled, label + ": the input ended");
}

// The lux typed at the prompt, asked again until it is a number >= 0.
Result<double> AskLux(const std::string& label) {
  for (std::string line; AskLine(label + ": lux at the marker: ", line);) {
    double lux = 0;
    char rest = 0;
    if (std::sscanf(line.c_str(), "%lf %c", &lux, &rest) == 1 && std::isfinite(lux) &&
        lux >= 0)
      return lux;
    std::cerr << "  not a number of lux (such as 150)\n";
  }
  return InputEnded(label);
}

Result<double> LuxAt(const Session& s, const Sample& stop, const std::string& label) {
  if (!std::isnan(s.o.lux)) return s.o.lux;
  if (s.o.lux_command.empty()) return AskLux(label);
  auto lux = capture::LuxFromCommand(s.o.lux_command, stop);
  if (!lux.ok()) return lux.status().Prefixed(label + ": --lux-command ");
  return lux;
}

// On a terminal (stderr), without --json: "stop 3/12: frame 5 of 12", rewritten
// as it goes and cleared at the end. Elsewhere nothing.
capture::FrameProgress ProgressOnTerminal(const Session& s, const std::string& label) {
  if (s.g.json || !isatty(STDERR_FILENO)) return nullptr;
  const int frames = s.o.frames_per_stop;
  return [label, frames](int written) {
    std::fprintf(stderr, "\r%s: frame %d of %d", label.c_str(), written, frames);
    if (written == frames) std::fprintf(stderr, "\r%60s\r", "");
    std::fflush(stderr);
  };
}

std::string Position(const Sample& stop) {
  return "x " + ShowNumber(stop.true_x_mm) + ", y " + ShowNumber(stop.true_y_mm) +
         ", z " + ShowNumber(stop.true_z_mm) + " mm";
}

// The stop kept: into the manifest, and said.
Status Keep(const Session& s, CaptureRun& run, const FrameStop& taken,
            const vision::StopMeasurement& m, const std::string& label) {
  LUXPOSE_RETURN_IF_ERROR(AppendToFrameManifest(run.dir, taken));
  const Sample& t = taken.truth;
  const int frames = m.stats.frames,
            used = m.stats.frames_found - m.stats.frames_outliers;
  run.taken.push_back({{"stop", *t.stop},
                       {"true_x_mm", t.true_x_mm},
                       {"true_y_mm", t.true_y_mm},
                       {"true_z_mm", t.true_z_mm},
                       {"lux", t.measured.lux},
                       {"measured_x_mm", m.x_mm},
                       {"measured_y_mm", m.y_mm},
                       {"measured_z_mm", m.z_mm},
                       {"frames", frames},
                       {"frames_used", used}});
  if (s.g.json) return Status::Ok();
  std::string counts = fmt::format("{} frame{}", frames, frames == 1 ? "" : "s");
  if (used != frames) counts += fmt::format(", {} used", used);
  Print("{}: z {:g} mm, measured {:.1f} mm ({}), {:g} lux\n", label, t.true_z_mm, m.z_mm,
        counts, t.measured.lux);
  std::fflush(stdout);
  return Status::Ok();
}

// Takes one stop: waits for the operator (unless --no-prompt), reads the light, records
// the frames and measures them; a stop without the marker is taken again when someone
// is there to move it, and refused otherwise.
Status TakeStop(const Session& s, CaptureRun& run, Sample stop,
                const std::string& label) {
  for (std::string line;;) {
    if (!s.o.no_prompt &&
        !AskLine(label + ": move the marker to " + Position(stop) + " and press Enter\n",
                 line)) {
      return InputEnded(label);
    }
    LUXPOSE_ASSIGN_OR_RETURN(stop.measured.lux, LuxAt(s, stop, label));
    s.source.DropQueued();
    auto taken = capture::RecordStop(s.source, run.dir, stop, s.o.frames_per_stop,
                                     ProgressOnTerminal(s, label));
    if (!taken.ok()) return taken.status().Prefixed(label + ": ");
    auto measured = capture::MeasureStop(s.detector, *taken);
    if (measured.ok()) return Keep(s, run, *taken, *measured, label);
    const Status& why = measured.status();
    if (why.code() != Code::kFailedPrecondition) return why.Prefixed(label + ": ");
    if (s.o.no_prompt)
      return why.Prefixed(label + " (" + Position(stop) + "): marker not found: ");
    std::cerr << label << ": marker not found: " << why.message()
              << "; take the stop again\n";
  }
}

// The error that stopped the run at its stop `next` (from 0), with what is kept.
Status Stopped(const Status& s, const CaptureRun& run, size_t next) {
  const size_t in_manifest = run.kept.size() + run.taken.size();
  return Status(s.code(), s.message() + "; " + std::to_string(in_manifest) + " of " +
                              std::to_string(run.stops.size()) + " stops are in " +
                              run.dir + "/manifest.csv, --resume continues from stop " +
                              std::to_string(next + 1));
}

void PrintRunStart(const Session& s, const CaptureRun& run) {
  if (s.g.json) return;
  const PlannedRun& r = run.rail;
  Print("{}{}{} stops into {}: x {:g}, y {:g} mm, z {:g} to {:g} mm by {:g}", run.name,
        run.name.empty() ? "" : ": ", run.stops.size(), run.dir, r.x_mm, r.y_mm,
        r.z_from_mm, r.z_to_mm, r.z_step_mm);
  if (!run.name.empty()) Print(", light {:g} to {:g} lux", r.lux_from, r.lux_to);
  Print("\n");
  if (run.kept.empty()) return;
  if (run.kept.size() == run.stops.size()) {
    Print("  all {} stops already in {}/manifest.csv (kept)\n", run.kept.size(), run.dir);
    return;
  }
  size_t next = 0;
  while (run.kept.count(static_cast<int>(next))) ++next;
  Print("  {} of {} stops already in {}/manifest.csv (kept); continuing at stop {}\n",
        run.kept.size(), run.stops.size(), run.dir, next + 1);
}

// "device run.avi: a recording of 30 frames (FFMPEG)"
void PrintDevice(const Session& s) {
  if (s.g.json) return;
  const vision::FrameSource& d = s.source;
  Print("device {}: {} ({})\n", d.spec(),
        d.recorded() ? fmt::format("a recording of {} frames", d.frame_count())
                     : std::string("a live source"),
        d.backend());
}

// Every stop of the run not in its manifest yet. A recording's frames of the stops kept
// are skipped, so that a recording of the whole run stays in step.
Status CaptureStops(Session& s, CaptureRun& run) {
  std::error_code ec;
  fs::create_directories(run.dir, ec);
  if (ec) return Internal("cannot create " + run.dir + ": " + ec.message());
  PrintRunStart(s, run);
  const size_t n = run.stops.size();
  for (size_t i = 0; i < n; ++i) {
    if (run.kept.count(static_cast<int>(i))) {
      s.frames_to_skip += s.source.recorded() ? s.o.frames_per_stop : 0;
      continue;
    }
    const std::string label = "stop " + std::to_string(i + 1) + "/" + std::to_string(n);
    Status status = s.source.Skip(std::exchange(s.frames_to_skip, 0))
                        .Prefixed(label + ", skipping the frames of the stops kept: ");
    if (status.ok()) status = TakeStop(s, run, run.stops[i], label);
    if (!status.ok()) return Stopped(status, run, i);
  }
  return Status::Ok();
}

json CaptureJson(const CaptureOptions& o, const std::vector<CaptureRun>& runs) {
  json out = json::array();
  for (const CaptureRun& run : runs) {
    out.push_back({{"dir", run.dir},
                   {"stops", run.stops.size()},
                   {"stops_kept", run.kept.size()},
                   {"taken", run.taken}});
  }
  return {{"camera_id", o.camera_id}, {"device", o.device}, {"runs", out}};
}

void PrintDone(const CaptureOptions& o, const std::vector<CaptureRun>& runs) {
  size_t stops = 0, taken = 0;
  for (const CaptureRun& run : runs) stops += run.stops.size(), taken += run.taken.size();
  const std::string folders = o.plan.empty() ? o.out : (fs::path(o.out) / "*").string();
  Print("{} stops in {} ({} taken now); upload with: luxposectl upload {} --frames {}\n",
        stops, folders, taken, o.camera_id, folders);
}

Status CheckLightSource(const CaptureOptions& o) {
  if (o.no_prompt && std::isnan(o.lux) && o.lux_command.empty()) {
    return InvalidArgument(
        "--no-prompt needs --lux L or --lux-command CMD: nobody is there to type the "
        "light");
  }
  return Status::Ok();
}

int Capture(const CaptureOptions& o, const Globals& g, Client& client) {
  auto runs = RunsOf(o);
  if (!runs.ok()) return Fail(runs.status());
  if (Status s = CheckLightSource(o); !s.ok()) return Fail(s);
  for (CaptureRun& run : *runs) {
    if (Status s = Prepare(run, o.resume); !s.ok()) return Fail(s);
  }
  auto detector = DetectorOf(client, o.camera_id);
  if (!detector.ok()) return Fail(detector.status());
  auto source = vision::FrameSource::Open(o.device);
  if (!source.ok()) return Fail(source.status().Prefixed("--device: "));
  Session session{o, g, **source, **detector};
  PrintDevice(session);
  for (CaptureRun& run : *runs) {
    if (Status s = CaptureStops(session, run); !s.ok()) return Fail(s);
  }
  return Emit(g, CaptureJson(o, *runs), [&] { PrintDone(o, *runs); });
}

void AddRailOptions(CLI::App* cmd, CaptureOptions& o) {
  auto* plan = cmd->add_option(
      "--plan", o.plan,
      "PLAN.json, what `luxposectl plan CAMERA ... --json` prints: every run in turn, "
      "each into its own folder under --out (run01, run02, ... as luxpose-rig --plan "
      "names them)");
  cmd->add_option("--z-from", o.z_from, "first stop's true z, mm")->excludes(plan);
  cmd->add_option("--z-to", o.z_to, "last stop's true z, mm (inclusive)")->excludes(plan);
  cmd->add_option("--z-step", o.z_step, "rail step, mm")
      ->excludes(plan)
      ->check(CLI::PositiveNumber);
  cmd->add_option("--x-mm", o.x_mm, "the rail's true x, mm (default 0)")->excludes(plan);
  cmd->add_option("--y-mm", o.y_mm, "the rail's true y, mm (default 0)")->excludes(plan);
}

void AddLightOptions(CLI::App* cmd, CaptureOptions& o) {
  auto* lux =
      cmd->add_option("--lux", o.lux, "the light at the marker at every stop, lux")
          ->check(CLI::NonNegativeNumber);
  cmd->add_option("--lux-command", o.lux_command,
                  "read the light at each stop by running CMD through /bin/sh: its "
                  "output, trimmed, is the lux; the stop's true position is in "
                  "LUXPOSE_X_MM, LUXPOSE_Y_MM, LUXPOSE_Z_MM, its number (from 1) in "
                  "LUXPOSE_STOP (default, without --lux: asked at the prompt)")
      ->excludes(lux);
}

}  // namespace

void AddCaptureCommand(CLI::App& app, Globals& g) {
  auto o = std::make_shared<CaptureOptions>();
  auto* cmd = app.add_subcommand(
      "capture",
      "take a calibration run from a camera, stop after stop, into a folder that "
      "`upload --frames` reads; each stop measured with the camera's intrinsics before "
      "the next");
  cmd->add_option("camera", o->camera_id, "camera id (registered with intrinsics)")
      ->required();
  cmd->add_option("--device", o->device,
                  "what cv::VideoCapture opens: a camera index (0), /dev/videoN, an RTSP "
                  "or HTTP URL, a GStreamer pipeline, a video file or an image sequence "
                  "(dir/img_%04d.png)")
      ->required();
  cmd->add_option("--out", o->out, "folder of frames and manifest.csv (created)")
      ->required();
  AddRailOptions(cmd, *o);
  cmd->add_option("--frames-per-stop", o->frames_per_stop,
                  "frames taken at each stop; the server finds the settled ones, which "
                  "must be more than half")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000));
  AddLightOptions(cmd, *o);
  cmd->add_flag("--no-prompt", o->no_prompt,
                "take each stop's frames at once, without waiting for Enter (a video "
                "file is read straight through); a stop without the marker fails");
  cmd->add_flag("--resume", o->resume,
                "keep the stops already in the folder's manifest.csv and take the rest "
                "(a recording's frames of the stops kept are skipped)");
  OnParsed(cmd, g, [o, &g](Client& c) { return Capture(*o, g, c); });
}

}  // namespace luxpose::cli
