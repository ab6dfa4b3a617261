// libFuzzer harness: arbitrary bytes parsed as the requests that write (a camera to
// register, samples to upload, a measurement to correct), validated as the server does,
// and applied to an in-memory store. Whatever the bytes, validation either refuses with a
// reason or the store takes the data, and the store stays consistent.
#include <cstdint>
#include <string>

#include "luxpose/v1/camera.pb.h"
#include "luxpose/v1/prediction.pb.h"
#include "luxpose/v1/run.pb.h"
#include "model/camera.h"
#include "model/correction.h"
#include "model/trainer.h"
#include "storage/store.h"
#include "wire/sample.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace luxpose;
  static auto store = std::move(storage::Store::Open(":memory:")).value();
  std::string bytes(reinterpret_cast<const char*>(data), size);

  v1::RegisterCameraRequest reg;
  if (reg.ParseFromString(bytes)) {
    Camera c;
    c.id = reg.camera().id();
    c.cell_id = reg.camera().cell_id();
    c.description = reg.camera().description();
    c.boundaries_lux.assign(reg.camera().boundaries_lux().begin(),
                            reg.camera().boundaries_lux().end());
    c.min_samples_per_range = reg.camera().min_samples_per_range();
    Status valid = ValidateCamera(c);
    if (!valid.ok() && valid.message().empty()) __builtin_trap();
    if (valid.ok()) (void)store->cameras().Create(c);
  }

  v1::SampleBatch batch;
  if (batch.ParseFromString(bytes) && batch.samples_size() > 0) {
    std::vector<Sample> samples;
    for (const auto& p : batch.samples()) {
      Sample s = wire::FromProto(p);
      if (!CheckSample(s)) samples.push_back(s);
    }
    Camera target;
    target.id = "fuzz";
    (void)store->cameras().Create(target);
    if (!samples.empty()) {
      auto run = store->runs().Insert("fuzz", {}, samples);
      if (run.ok() && run->samples != static_cast<int64_t>(samples.size()))
        __builtin_trap();
      TrainOptions options;
      options.light_ranges = LightRanges::Default();
      auto model = TrainModel(samples, options);
      if (model.ok()) {
        for (const auto& s : samples) (void)Correct(*model, s.measured, true);
      }
      if (run.ok()) (void)store->runs().Delete("fuzz", run->id);
    }
  }

  v1::PredictRequest predict;
  if (predict.ParseFromString(bytes)) {
    Measurement m{predict.measurement().x_mm(), predict.measurement().y_mm(),
                  predict.measurement().z_mm(), predict.measurement().lux()};
    (void)ValidateMeasurement(m);
    (void)ValidateCameraId(predict.camera_id());
  }
  return 0;
}
