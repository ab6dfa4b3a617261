// What the server domain's unit tests share: its parts wired as the Engine wires them,
// over a real SQLite file in a fresh directory, with the bundled real run to calibrate
// with. No server process, no gRPC.
#pragma once

#include <gtest/gtest.h>

#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "server/domain/cameras.h"
#include "server/domain/engine_observer.h"
#include "server/domain/extrinsics_manager.h"
#include "server/domain/monitor.h"
#include "server/domain/predictor.h"
#include "server/domain/training.h"
#include "server/domain/version_manager.h"
#include "storage/store.h"
#include "testing/bundled_run.h"
#include "testing/temp_dir.h"

namespace luxpose::server {

using luxpose::testing::BundledRun;
using luxpose::testing::kBundledRunStops;
using luxpose::testing::TempDir;

// The store at `path`, or the test ends here (nothing can run without it).
inline std::unique_ptr<storage::Store> OpenStoreOrDie(const std::string& path) {
  auto store = storage::Store::Open(path);
  if (!store.ok()) {
    ADD_FAILURE() << store.status().ToString();
    std::abort();
  }
  return std::move(store).value();
}

class DomainTest : public ::testing::Test {
 protected:
  DomainTest()
      : store_(OpenStoreOrDie(dir_.File("luxpose.db"))),
        versions_(*store_, observer_, [](const std::string&) {}),
        extrinsics_(*store_, versions_.events()),
        cameras_(*store_, versions_, observer_, UploadLimits()),
        training_(*store_, versions_, cameras_, observer_, "domain-test"),
        predictor_(*store_, versions_, extrinsics_, observer_, vision::FrameLimits()),
        monitor_(*store_, versions_, extrinsics_, cameras_, observer_) {}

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
  std::unique_ptr<storage::Store> store_;
  EngineObserver observer_;
  VersionManager versions_;
  ExtrinsicsManager extrinsics_;
  Cameras cameras_;
  Training training_;
  Predictor predictor_;
  Monitor monitor_;
};

// A measurement inside the bundled run's trained domain (stop 15: 547 mm at 185 lux).
inline Measurement InsideTheRun() { return Measurement{-10.7, 33.3, 547.0, 185.0}; }

}  // namespace luxpose::server
