// The cameras table: one row per camera, its vision settings in columns of their own.
#include "storage/camera_table.h"

#include <charconv>
#include <sstream>

#include "common/clock.h"
#include "common/text.h"
#include "model/light_ranges.h"
#include "storage/columns.h"
#include "storage/store_rows.h"

namespace luxpose::storage {
namespace {

// Distortion terms as stored: JoinNumbers's "k1,k2,...", empty for none.
Result<std::vector<double>> SplitNumbers(const std::string& text) {
  std::vector<double> out;
  std::stringstream in(text);
  std::string item;
  while (!text.empty() && std::getline(in, item, ',')) {
    double v = 0;
    const char* end = item.data() + item.size();
    auto [ptr, ec] = std::from_chars(item.data(), end, v);
    if (ec != std::errc() || ptr != end) return Internal("not a number list: " + text);
    out.push_back(v);
  }
  return out;
}

Result<std::vector<double>> ReadBoundaries(const std::string& text) {
  return ParseBoundaries(text);
}

constexpr Columns<22> kCamera{{"id",
                               "cell_id",
                               "description",
                               "boundaries_lux",
                               "min_samples_per_range",
                               "created_at",
                               "fx",
                               "fy",
                               "cx",
                               "cy",
                               "k1",
                               "k2",
                               "p1",
                               "p2",
                               "k3",
                               "image_width",
                               "image_height",
                               "marker_dictionary",
                               "marker_ids",
                               "marker_mm",
                               "distortion",
                               "distortion_model"}};

// A camera stored before schema 8 has its five terms in k1..k3 only.
Result<Intrinsics> ReadIntrinsics(const Statement& s, const std::string& camera_id) {
  Intrinsics in{s.Double(kCamera["fx"]),
                s.Double(kCamera["fy"]),
                s.Double(kCamera["cx"]),
                s.Double(kCamera["cy"]),
                {},
                static_cast<int>(s.Int(kCamera["image_width"])),
                static_cast<int>(s.Int(kCamera["image_height"]))};
  if (s.IsNull(kCamera["distortion"])) {
    in.distortion = {s.Double(kCamera["k1"]), s.Double(kCamera["k2"]),
                     s.Double(kCamera["p1"]), s.Double(kCamera["p2"]),
                     s.Double(kCamera["k3"])};
    return in;
  }
  auto terms = SplitNumbers(s.Text(kCamera["distortion"]));
  auto model = ParseDistortionModel(s.Text(kCamera["distortion_model"]));
  if (!terms.ok() || !model)
    return Internal("stored camera " + camera_id + ": unreadable distortion");
  in.distortion = *terms;
  in.model = *model;
  return in;
}

void BindVision(Statement& s, const VisionConfig& vision) {
  const Intrinsics& in = vision.intrinsics;
  s.Bind(kCamera.Param("fx"), in.fx).Bind(kCamera.Param("fy"), in.fy);
  s.Bind(kCamera.Param("cx"), in.cx).Bind(kCamera.Param("cy"), in.cy);
  // k1..k3 keep the first five terms readable by a server before schema 8.
  constexpr int kFirstTerm = kCamera.Param("k1");
  static_assert(kCamera.Param("k3") == kFirstTerm + 4);
  for (int k = 0; k < 5; ++k) s.Bind(kFirstTerm + k, in.Coefficient(k));
  s.Bind(kCamera.Param("image_width"), int64_t{in.width});
  s.Bind(kCamera.Param("image_height"), int64_t{in.height});
  s.Bind(kCamera.Param("marker_dictionary"), vision.marker.dictionary);
  s.Bind(kCamera.Param("marker_ids"), JoinIds(vision.marker.ids));
  s.Bind(kCamera.Param("marker_mm"), vision.marker.side_mm);
  s.Bind(kCamera.Param("distortion"), JoinNumbers(in.distortion));
  s.Bind(kCamera.Param("distortion_model"), std::string(DistortionModelName(in.model)));
}

Result<Camera> ReadCamera(const Statement& s) {
  Camera c;
  c.id = s.Text(kCamera["id"]);
  c.cell_id = s.Text(kCamera["cell_id"]);
  c.description = s.Text(kCamera["description"]);
  auto boundaries = ReadBoundaries(s.Text(kCamera["boundaries_lux"]));
  if (!boundaries.ok())
    return Internal("stored camera " + c.id + ": " + boundaries.status().message());
  c.boundaries_lux = *boundaries;
  c.min_samples_per_range =
      static_cast<uint32_t>(s.Int(kCamera["min_samples_per_range"]));
  c.created_at_unix = s.Int(kCamera["created_at"]);
  if (!s.IsNull(kCamera["fx"])) {
    VisionConfig v;
    LUXPOSE_ASSIGN_OR_RETURN(v.intrinsics, ReadIntrinsics(s, c.id));
    v.marker.dictionary = s.Text(kCamera["marker_dictionary"]);
    for (int64_t id : SplitIds(s.Text(kCamera["marker_ids"])))
      v.marker.ids.push_back(static_cast<int>(id));
    v.marker.side_mm = s.Double(kCamera["marker_mm"]);
    c.vision = v;
  }
  return c;
}

}  // namespace

Result<Camera> CameraTable::Create(Camera camera) {
  std::lock_guard lock(mu_);
  camera.created_at_unix = NowUnix();
  Transaction txn(db_);
  LUXPOSE_RETURN_IF_ERROR(txn.status());
  if (RequireCamera(db_, camera.id).ok()) {
    return AlreadyExists("camera '" + camera.id + "' is already registered");
  }
  LUXPOSE_ASSIGN_OR_RETURN(
      auto s, db_.Prepare("INSERT INTO cameras (" + kCamera.List() + ") VALUES (" +
                          kCamera.Placeholders() + ")"));
  s.Bind(kCamera.Param("id"), camera.id).Bind(kCamera.Param("cell_id"), camera.cell_id);
  s.Bind(kCamera.Param("description"), camera.description);
  s.Bind(kCamera.Param("boundaries_lux"), FormatBoundaries(camera.boundaries_lux));
  s.Bind(kCamera.Param("min_samples_per_range"), int64_t{camera.min_samples_per_range});
  s.Bind(kCamera.Param("created_at"), camera.created_at_unix);
  if (camera.vision) BindVision(s, *camera.vision);
  LUXPOSE_RETURN_IF_ERROR(s.Run());
  LUXPOSE_RETURN_IF_ERROR(txn.Commit());
  return camera;
}

Result<Camera> CameraTable::Get(const std::string& camera_id) {
  std::lock_guard lock(mu_);
  LUXPOSE_ASSIGN_OR_RETURN(
      auto s, db_.Prepare("SELECT " + kCamera.List() + " FROM cameras WHERE id = ?"));
  s.Bind(1, camera_id);
  if (s.Step()) return ReadCamera(s);
  LUXPOSE_RETURN_IF_ERROR(s.status());
  return NotFound("camera '" + camera_id + "' is not registered",
                  ErrorInfo{"CAMERA_NOT_FOUND", {}});
}

Result<Camera> CameraTable::SetImageSizeIfUnset(const std::string& camera_id, int width,
                                                int height) {
  {
    std::lock_guard lock(mu_);
    LUXPOSE_ASSIGN_OR_RETURN(
        auto s, db_.Prepare("UPDATE cameras SET image_width = ?, image_height = ? "
                            "WHERE id = ? AND fx IS NOT NULL AND image_width = 0"));
    s.Bind(1, int64_t{width}).Bind(2, int64_t{height}).Bind(3, camera_id);
    LUXPOSE_RETURN_IF_ERROR(s.Run());
  }
  return Get(camera_id);
}

Result<std::vector<Camera>> CameraTable::List(const std::string& cell_id) {
  std::lock_guard lock(mu_);
  LUXPOSE_ASSIGN_OR_RETURN(
      auto s, db_.Prepare("SELECT " + kCamera.List() +
                          " FROM cameras WHERE ?1 = '' OR cell_id = ?1 ORDER BY id"));
  s.Bind(1, cell_id);
  std::vector<Camera> out;
  while (s.Step()) {
    LUXPOSE_ASSIGN_OR_RETURN(auto c, ReadCamera(s));
    out.push_back(std::move(c));
  }
  LUXPOSE_RETURN_IF_ERROR(s.status());
  return out;
}

Result<CameraDeletion> CameraTable::Delete(const std::string& camera_id) {
  std::lock_guard lock(mu_);
  Transaction txn(db_);
  LUXPOSE_RETURN_IF_ERROR(txn.status());
  LUXPOSE_RETURN_IF_ERROR(RequireCamera(db_, camera_id));
  LUXPOSE_ASSIGN_OR_RETURN(
      auto counts,
      db_.Prepare(
          "SELECT (SELECT COUNT(*) FROM runs WHERE camera_id = ?1 AND complete = 1), "
          "(SELECT COALESCE(SUM(sample_count), 0) FROM runs WHERE camera_id = ?1 AND "
          "complete = 1), "
          "(SELECT COUNT(*) FROM model_versions WHERE camera_id = ?1)"));
  counts.Bind(1, camera_id);
  if (!counts.Step()) return db_.Error("count");
  CameraDeletion d{counts.Int(0), counts.Int(1), counts.Int(2)};
  LUXPOSE_ASSIGN_OR_RETURN(auto del, db_.Prepare("DELETE FROM cameras WHERE id = ?"));
  del.Bind(1, camera_id);
  LUXPOSE_RETURN_IF_ERROR(del.Run());
  LUXPOSE_RETURN_IF_ERROR(NotifyModelsChanged(db_, camera_id));
  LUXPOSE_RETURN_IF_ERROR(txn.Commit());
  return d;
}

}  // namespace luxpose::storage
