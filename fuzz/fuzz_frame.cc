// libFuzzer harness: arbitrary bytes as an encoded frame and as raw pixels, decoded with
// the server's limits and, when they decode, searched for markers.
#include <cstdint>
#include <string>

#include "vision/detector.h"
#include "vision/frame.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace luxpose;
  static const auto detector = [] {
    VisionConfig config;
    config.intrinsics = {100, 100, 16, 16, {}, 32, 32};
    return *vision::MarkerDetector::Make(config);
  }();
  vision::FrameLimits limits;
  limits.max_frame_bytes = 1 << 20;
  limits.max_pixels = 1 << 20;

  std::string bytes(reinterpret_cast<const char*>(data), size);
  vision::FrameView encoded;
  encoded.encoded = bytes;
  auto image = vision::DecodeFrame(encoded, limits);
  if (image.ok() && image->cols == 32 && image->rows == 32)
    (void)detector->Detect(*image);

  if (size >= 3) {
    vision::FrameView raw;
    raw.width = data[0] % 64;
    raw.height = data[1] % 64;
    raw.channels = data[2] % 4;
    raw.pixels = std::string_view(bytes).substr(3);
    auto decoded = vision::DecodeFrame(raw, limits);
    if (decoded.ok() && decoded->cols == 32 && decoded->rows == 32) {
      (void)detector->Detect(*decoded);
    }
  }
  return 0;
}
