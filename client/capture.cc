#include "client/capture.h"

#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "common/text.h"
#include "formats/csv.h"
#include "formats/plan_json.h"
#include "vision/frame.h"

namespace luxpose::capture {

namespace fs = std::filesystem;

std::vector<Sample> StopsOf(const PlannedRun& run) {
  std::vector<Sample> stops;
  for (double z : StopDepths(run)) {
    Sample s;
    s.true_x_mm = run.x_mm;
    s.true_y_mm = run.y_mm;
    s.true_z_mm = z;
    s.stop = static_cast<int32_t>(stops.size());
    stops.push_back(s);
  }
  return stops;
}

std::string FrameFileName(int stop, int frame) {
  char name[40];
  std::snprintf(name, sizeof name, "stop%04d_f%03d.png", stop, frame);
  return name;
}

namespace {

// What `command` prints on its standard output, run by /bin/sh; INVALID_ARGUMENT when
// it cannot be run or does not exit 0.
Result<std::string> OutputOf(const std::string& command) {
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) return InvalidArgument("cannot run " + Quoted(command));
  std::string out;
  char buffer[256];
  for (size_t n; (n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0;)
    out.append(buffer, n);
  const int status = pclose(pipe);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    return InvalidArgument(Quoted(command) + " failed (exit status " +
                           std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1) +
                           ")");
  }
  return out;
}

std::string Trimmed(const std::string& text) {
  const char* space = " \t\r\n";
  const size_t first = text.find_first_not_of(space);
  if (first == std::string::npos) return "";
  return text.substr(first, text.find_last_not_of(space) - first + 1);
}

}  // namespace

Result<double> LuxFromCommand(const std::string& command, const Sample& stop) {
  setenv("LUXPOSE_X_MM", ShowNumber(stop.true_x_mm).c_str(), 1);
  setenv("LUXPOSE_Y_MM", ShowNumber(stop.true_y_mm).c_str(), 1);
  setenv("LUXPOSE_Z_MM", ShowNumber(stop.true_z_mm).c_str(), 1);
  setenv("LUXPOSE_STOP", std::to_string(stop.stop.value_or(0) + 1).c_str(), 1);
  LUXPOSE_ASSIGN_OR_RETURN(auto out, OutputOf(command));
  const std::string text = Trimmed(out);
  char* end = nullptr;
  const double lux = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size() || !std::isfinite(lux) ||
      lux < 0) {
    return InvalidArgument(Quoted(command) + " printed " + Quoted(Printable(text, 80)) +
                           ", not a number of lux (expected one number >= 0, such as "
                           "'150')");
  }
  return lux;
}

Result<std::set<int>> StopsInManifest(const std::string& dir,
                                      const std::vector<Sample>& stops) {
  std::set<int> kept;
  if (!fs::exists(fs::path(dir) / "manifest.csv")) return kept;
  LUXPOSE_ASSIGN_OR_RETURN(auto written, ReadFrameManifest(dir));
  for (const FrameStop& w : written) {
    const int n = w.truth.stop.value_or(-1);
    const bool known = n >= 0 && n < static_cast<int>(stops.size());
    if (!known || stops[n].true_x_mm != w.truth.true_x_mm ||
        stops[n].true_y_mm != w.truth.true_y_mm ||
        stops[n].true_z_mm != w.truth.true_z_mm) {
      return InvalidArgument(
          dir + "/manifest.csv line " + std::to_string(w.line) + ": stop " +
          std::to_string(n) + " at x " + ShowNumber(w.truth.true_x_mm) + ", y " +
          ShowNumber(w.truth.true_y_mm) + ", z " + ShowNumber(w.truth.true_z_mm) +
          " mm is not a stop of this run: the folder holds another run");
    }
    kept.insert(n);
  }
  return kept;
}

Result<FrameStop> RecordStop(vision::FrameSource& source, const std::string& dir,
                             const Sample& stop, int count,
                             const FrameProgress& progress) {
  FrameStop recorded{stop, {}, 0};
  for (int f = 0; f < count; ++f) {
    LUXPOSE_ASSIGN_OR_RETURN(cv::Mat frame, source.Next());
    const std::string path =
        (fs::path(dir) / FrameFileName(stop.stop.value_or(0), f)).string();
    if (!cv::imwrite(path, frame)) return Internal("cannot write " + path);
    recorded.frame_paths.push_back(path);
    if (progress) progress(f + 1);
  }
  return recorded;
}

Result<vision::StopMeasurement> MeasureStop(const vision::MarkerDetector& detector,
                                            const FrameStop& stop) {
  std::vector<vision::Detection> detections;
  for (const std::string& path : stop.frame_paths) {
    LUXPOSE_ASSIGN_OR_RETURN(auto bytes, ReadFile(path));
    vision::FrameView view;
    view.encoded = bytes;
    auto image = vision::DecodeFrame(view, vision::FrameLimits());
    if (!image.ok()) return image.status().Prefixed(path + ": ");
    auto detection = detector.Detect(*image);
    if (!detection.ok()) return detection.status().Prefixed(path + ": ");
    detections.push_back(std::move(detection).value());
  }
  return vision::AggregateStop(detections, static_cast<int>(detections.size()),
                               vision::Settling::kFind);
}

}  // namespace luxpose::capture
