#include "vision/frame.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>

namespace luxpose::vision {
namespace {

uint32_t BigEndian(std::string_view b, size_t at, int bytes) {
  uint32_t v = 0;
  for (int i = 0; i < bytes; ++i) v = (v << 8) | static_cast<unsigned char>(b[at + i]);
  return v;
}

// Width and height from a PNG or JPEG header, without decoding; nothing when the bytes
// are neither.
std::optional<std::pair<uint32_t, uint32_t>> PeekSize(std::string_view b) {
  static constexpr std::string_view kPng("\x89PNG\r\n\x1a\n", 8);
  if (b.size() >= 24 && b.substr(0, 8) == kPng && b.substr(12, 4) == "IHDR") {
    return std::make_pair(BigEndian(b, 16, 4), BigEndian(b, 20, 4));
  }
  if (b.size() < 4 || static_cast<unsigned char>(b[0]) != 0xFF ||
      static_cast<unsigned char>(b[1]) != 0xD8) {
    return std::nullopt;
  }
  // JPEG: walk the segments to the first start-of-frame marker.
  size_t at = 2;
  while (at + 9 < b.size()) {
    if (static_cast<unsigned char>(b[at]) != 0xFF) return std::nullopt;
    unsigned char marker = static_cast<unsigned char>(b[at + 1]);
    if (marker == 0xFF) {
      ++at;
      continue;
    }
    uint32_t length = BigEndian(b, at + 2, 2);
    bool sof = marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 &&
               marker != 0xCC;
    if (sof) return std::make_pair(BigEndian(b, at + 7, 2), BigEndian(b, at + 5, 2));
    at += 2 + length;
  }
  return std::nullopt;
}

Status TooLarge(size_t bytes, size_t max) {
  return Status(Code::kResourceExhausted,
                "frame is " + std::to_string(bytes) + " bytes; the maximum is " +
                    std::to_string(max) + " (--max-frame-bytes)",
                ErrorInfo{"FRAME_TOO_LARGE", {}});
}

Status BadFrame(std::string message) {
  return InvalidArgument(std::move(message), ErrorInfo{"INVALID_FRAME", {}});
}

// A frame too small to hold a marker anyone could read is no camera's frame.
Status CheckSize(uint64_t width, uint64_t height) {
  if (width >= kMinFrameSide && height >= kMinFrameSide) return Status::Ok();
  return InvalidArgument("frame is " + std::to_string(width) + "x" +
                             std::to_string(height) + " pixels; accepted: at least " +
                             std::to_string(kMinFrameSide) + " pixels each way",
                         ErrorInfo{"FRAME_TOO_SMALL",
                                   {{"value", std::to_string(std::min(width, height))},
                                    {"lo", std::to_string(kMinFrameSide)}}});
}

}  // namespace

Result<cv::Mat> DecodeFrame(const FrameView& frame, const FrameLimits& limits) {
  if (!frame.encoded.empty()) {
    if (frame.encoded.size() > limits.max_frame_bytes) {
      return TooLarge(frame.encoded.size(), limits.max_frame_bytes);
    }
    auto size = PeekSize(frame.encoded);
    if (!size) {
      return BadFrame("frame bytes (" + std::to_string(frame.encoded.size()) +
                      ") are not a PNG or JPEG image");
    }
    LUXPOSE_RETURN_IF_ERROR(CheckSize(size->first, size->second));
    uint64_t pixels = uint64_t{size->first} * size->second;
    if (pixels > limits.max_pixels) {
      return Status(Code::kResourceExhausted,
                    "frame decodes to " + std::to_string(size->first) + "x" +
                        std::to_string(size->second) + " pixels; the maximum is " +
                        std::to_string(limits.max_pixels) + " pixels",
                    ErrorInfo{"FRAME_TOO_LARGE", {}});
    }
    cv::Mat bytes(1, static_cast<int>(frame.encoded.size()), CV_8U,
                  const_cast<char*>(frame.encoded.data()));
    cv::Mat gray;
    try {
      gray = cv::imdecode(bytes, cv::IMREAD_GRAYSCALE);
    } catch (const cv::Exception& e) {
      return BadFrame(std::string("frame cannot be decoded: ") + e.err.substr(0, 160));
    }
    if (gray.empty() || gray.cols != static_cast<int>(size->first) ||
        gray.rows != static_cast<int>(size->second)) {
      return BadFrame("frame bytes (" + std::to_string(frame.encoded.size()) +
                      ") are corrupt or truncated: the image cannot be decoded");
    }
    return gray;
  }

  if (frame.pixels.empty()) {
    return BadFrame("frame is empty; send encoded PNG/JPEG bytes or raw pixels");
  }
  if (frame.pixels.size() > limits.max_frame_bytes) {
    return TooLarge(frame.pixels.size(), limits.max_frame_bytes);
  }
  if (frame.channels != 1 && frame.channels != 3) {
    return BadFrame("raw frame has " + std::to_string(frame.channels) +
                    " channels; accepted: 1 (gray) or 3 (BGR)");
  }
  if (frame.width <= 0 || frame.height <= 0) {
    return BadFrame("raw frame size " + std::to_string(frame.width) + "x" +
                    std::to_string(frame.height) + " is not positive");
  }
  LUXPOSE_RETURN_IF_ERROR(CheckSize(frame.width, frame.height));
  uint64_t expected = uint64_t{static_cast<uint32_t>(frame.width)} *
                      static_cast<uint32_t>(frame.height) * frame.channels;
  if (expected != frame.pixels.size()) {
    return BadFrame("raw frame holds " + std::to_string(frame.pixels.size()) +
                    " bytes, but " + std::to_string(frame.width) + "x" +
                    std::to_string(frame.height) + "x" + std::to_string(frame.channels) +
                    " needs " + std::to_string(expected));
  }
  cv::Mat view(frame.height, frame.width, frame.channels == 1 ? CV_8UC1 : CV_8UC3,
               const_cast<char*>(frame.pixels.data()));
  cv::Mat gray;
  if (frame.channels == 1) {
    gray = view;  // borrowed: valid while the caller's bytes are
  } else {
    cv::cvtColor(view, gray, cv::COLOR_BGR2GRAY);
  }
  return gray;
}

}  // namespace luxpose::vision
