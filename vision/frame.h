// Camera frames as they arrive: encoded PNG/JPEG bytes or raw 8-bit pixels, decoded to
// an 8-bit gray image with size limits checked before any large allocation.
#pragma once

#include <opencv2/core.hpp>
#include <string_view>

#include "common/status.h"

namespace luxpose::vision {

// A view of a frame's bytes; the bytes must outlive the call that uses it.
struct FrameView {
  std::string_view encoded;  // PNG or JPEG, or empty for raw
  int width = 0;
  int height = 0;
  int channels = 0;  // raw only: 1 (gray) or 3 (BGR)
  std::string_view pixels;
};

struct FrameLimits {
  // Largest frame accepted, encoded or raw, in bytes.
  size_t max_frame_bytes = 16u << 20;
  // Largest decoded image, in pixels (guards against decompression bombs).
  size_t max_pixels = 40'000'000;
};

// The smallest frame side taken: smaller holds no marker a version could answer.
inline constexpr int kMinFrameSide = 32;

// RESOURCE_EXHAUSTED above the limits (reason FRAME_TOO_LARGE); INVALID_ARGUMENT for a
// frame under kMinFrameSide a side (FRAME_TOO_SMALL), for empty, corrupt or truncated
// bytes, or raw pixels that do not match width x height x channels (INVALID_FRAME).
Result<cv::Mat> DecodeFrame(const FrameView& frame, const FrameLimits& limits);

}  // namespace luxpose::vision
