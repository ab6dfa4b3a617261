#include "vision/png_dpi.h"

#include <array>
#include <cmath>
#include <cstdint>
#include <opencv2/imgcodecs.hpp>
#include <vector>

namespace luxpose::vision {
namespace {

constexpr double kMetresPerInch = 0.0254;
constexpr size_t kSignature = 8;                      // PNG's signature bytes
constexpr size_t kIhdrEnd = kSignature + 8 + 13 + 4;  // length, type, data, CRC

// CRC-32 of PNG chunks (ISO 3309, as zlib's crc32).
uint32_t Crc32(const std::string& bytes) {
  static const std::array<uint32_t, 256> table = [] {
    std::array<uint32_t, 256> t{};
    for (uint32_t n = 0; n < 256; ++n) {
      uint32_t c = n;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[n] = c;
    }
    return t;
  }();
  uint32_t c = 0xFFFFFFFFu;
  for (unsigned char b : bytes) c = table[(c ^ b) & 0xFF] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

void PutBigEndian(std::string& out, uint32_t v) {
  for (int shift = 24; shift >= 0; shift -= 8)
    out.push_back(static_cast<char>(v >> shift));
}

uint32_t BigEndianAt(const std::string& s, size_t at) {
  uint32_t v = 0;
  for (size_t k = 0; k < 4; ++k) v = (v << 8) | static_cast<unsigned char>(s[at + k]);
  return v;
}

}  // namespace

Result<std::string> EncodePngWithDpi(const cv::Mat& image, double dpi) {
  std::vector<uchar> encoded;
  if (image.empty() || !cv::imencode(".png", image, encoded)) {
    return Internal("the image cannot be encoded as PNG");
  }
  std::string png(encoded.begin(), encoded.end());
  const uint32_t per_metre = static_cast<uint32_t>(std::lround(dpi / kMetresPerInch));
  std::string chunk = "pHYs";
  PutBigEndian(chunk, per_metre);
  PutBigEndian(chunk, per_metre);
  chunk.push_back(1);  // unit: the metre
  std::string framed;
  PutBigEndian(framed, 9);
  framed += chunk;
  PutBigEndian(framed, Crc32(chunk));
  png.insert(kIhdrEnd, framed);
  return png;
}

double PngDpi(const std::string& png) {
  for (size_t at = kSignature; at + 12 <= png.size();) {
    const uint32_t length = BigEndianAt(png, at);
    const std::string type = png.substr(at + 4, 4);
    if (type == "pHYs" && length == 9 && at + 8 + 9 <= png.size() && png[at + 16] == 1) {
      return BigEndianAt(png, at + 8) * kMetresPerInch;
    }
    if (type == "IDAT" || type == "IEND") break;
    at += 12 + static_cast<size_t>(length);
  }
  return 0;
}

}  // namespace luxpose::vision
