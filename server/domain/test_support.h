// What the server domain's unit tests share: the parts of an Engine over a real SQLite
// file in a fresh directory, with the bundled real run to calibrate with. No server
// process, no gRPC.
#pragma once

#include <gtest/gtest.h>

#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "server/domain/engine.h"
#include "testing/bundled_run.h"
#include "testing/temp_dir.h"

namespace luxpose::server {

using luxpose::testing::BundledRun;
using luxpose::testing::kBundledRunStops;
using luxpose::testing::TempDir;

// The domain as the server opens it, on a SQLite file at `path`, or the test ends here
// (nothing can run without it).
inline std::unique_ptr<Engine> OpenEngineOrDie(const std::string& path) {
  EngineOptions options;
  options.db_path = path;
  options.server_build = "domain-test";
  auto engine = Engine::Open(options);
  if (!engine.ok()) {
    ADD_FAILURE() << engine.status().ToString();
    std::abort();
  }
  return std::move(engine).value();
}

// The parts of one Engine, each under its own name.
class DomainTest : public ::testing::Test {
 protected:
  // Registers a camera with the bundled run's light ranges (165 and 200 lux).
  CameraView Register(const std::string& id) {
    Camera camera;
    camera.id = id;
    camera.cell_id = "cell-1";
    camera.boundaries_lux = {165, 200};
    auto view = cameras_.Register(camera);
    EXPECT_TRUE(view.ok()) << view.status().ToString();
    return view.ok() ? *view : CameraView();
  }

  // The samples uploaded as one run of the camera.
  UploadOutcome Upload(const std::string& id, const std::vector<Sample>& samples,
                       RunMeta meta = {}) {
    auto upload = cameras_.BeginUpload(id, meta, false);
    EXPECT_TRUE(upload.ok()) << upload.status().ToString();
    if (!upload.ok()) return {};
    for (const Sample& s : samples) EXPECT_TRUE((*upload)->Add(s).ok());
    auto out = (*upload)->Finish();
    EXPECT_TRUE(out.ok()) << out.status().ToString();
    return out.ok() ? *out : UploadOutcome();
  }

  // A camera registered, with the bundled run and its first version (production).
  ModelHandle Calibrated(const std::string& id) {
    Register(id);
    Upload(id, BundledRun());
    auto trained = training_.Train(id, {}, std::nullopt);
    EXPECT_TRUE(trained.ok()) << trained.status().ToString();
    return trained.ok() ? trained->model : nullptr;
  }

  TempDir dir_;
  std::unique_ptr<Engine> engine_ = OpenEngineOrDie(dir_.File("luxpose.db"));
  VersionManager& versions_ = engine_->versions();
  Cameras& cameras_ = engine_->cameras();
  Training& training_ = engine_->training();
  Predictor& predictor_ = engine_->predictor();
  Monitor& monitor_ = engine_->monitor();
};

// A measurement inside the bundled run's trained domain (stop 15: 547 mm at 185 lux).
inline Measurement InsideTheRun() { return Measurement{-10.7, 33.3, 547.0, 185.0}; }

}  // namespace luxpose::server
