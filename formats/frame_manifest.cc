#include "formats/frame_manifest.h"

#include <charconv>
#include <filesystem>
#include <fstream>
#include <map>

#include "formats/csv.h"

namespace luxpose {

Result<std::vector<FrameStop>> ReadFrameManifest(const std::string& dir) {
  namespace fs = std::filesystem;
  std::string path = (fs::path(dir) / "manifest.csv").string();
  LUXPOSE_ASSIGN_OR_RETURN(auto text, ReadFile(path));
  auto table = CsvTable::Parse(
      text, {"file", "true_x_mm", "true_y_mm", "true_z_mm", "lux"}, {"stop"});
  if (!table.ok())
    return Status(table.status().code(), path + ": " + table.status().message());

  std::vector<FrameStop> stops;
  std::map<int32_t, size_t> by_stop;
  for (const auto& row : table->rows()) {
    auto fail = [&](const Status& s) {
      return Status(s.code(), path + ": " + s.message());
    };
    Sample truth;
    double* fields[] = {&truth.true_x_mm, &truth.true_y_mm, &truth.true_z_mm,
                        &truth.measured.lux};
    const char* names[] = {"true_x_mm", "true_y_mm", "true_z_mm", "lux"};
    for (size_t c = 0; c < std::size(fields); ++c) {
      auto v = table->Number(row, names[c]);
      if (!v.ok()) return fail(v.status());
      *fields[c] = *v;
    }
    auto stop = table->OptionalInt(row, "stop");
    if (!stop.ok()) return fail(stop.status());
    truth.stop = *stop;
    std::string file = table->Cell(row, "file");
    if (file.empty()) {
      return fail(
          InvalidArgument("line " + std::to_string(row.line) + ": 'file' is empty"));
    }
    std::string frame = (fs::path(dir) / file).string();

    auto known = truth.stop ? by_stop.find(*truth.stop) : by_stop.end();
    if (known == by_stop.end()) {
      if (truth.stop) by_stop[*truth.stop] = stops.size();
      stops.push_back({truth, {frame}, row.line});
      continue;
    }
    FrameStop& s = stops[known->second];
    if (s.truth.true_x_mm != truth.true_x_mm || s.truth.true_y_mm != truth.true_y_mm ||
        s.truth.true_z_mm != truth.true_z_mm ||
        s.truth.measured.lux != truth.measured.lux) {
      return fail(InvalidArgument(
          "line " + std::to_string(row.line) + ": stop " + std::to_string(*truth.stop) +
          " has other ground truth or lux than on line " + std::to_string(s.line)));
    }
    s.frame_paths.push_back(frame);
  }
  return stops;
}

namespace {

// The shortest text that reads back as exactly `v`.
std::string Exact(double v) {
  char text[32];
  auto end = std::to_chars(text, text + sizeof text, v).ptr;
  return std::string(text, end);
}

}  // namespace

Status AppendToFrameManifest(const std::string& dir, const FrameStop& stop) {
  namespace fs = std::filesystem;
  const fs::path path = fs::path(dir) / "manifest.csv";
  std::error_code ec;
  const bool fresh = !fs::exists(path, ec) || fs::file_size(path, ec) == 0;
  std::string rows = fresh ? "file,true_x_mm,true_y_mm,true_z_mm,lux,stop\n" : "";
  const Sample& t = stop.truth;
  const std::string fields = "," + Exact(t.true_x_mm) + "," + Exact(t.true_y_mm) + "," +
                             Exact(t.true_z_mm) + "," + Exact(t.measured.lux) + "," +
                             std::to_string(t.stop.value_or(0)) + "\n";
  for (const std::string& frame : stop.frame_paths)
    rows += fs::path(frame).filename().string() + fields;
  std::ofstream out(path, std::ios::app);
  out << rows << std::flush;
  if (!out) return Internal("cannot write " + path.string());
  return Status::Ok();
}

std::string SourceOf(const FrameStop& stop) {
  const std::vector<std::string>& paths = stop.frame_paths;
  if (paths.empty()) return "";
  std::string first = std::filesystem::path(paths.front()).filename().string();
  if (paths.size() == 1) return first;
  return first + " and " + std::to_string(paths.size() - 1) + " more";
}

}  // namespace luxpose
