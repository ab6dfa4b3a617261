#include "vision/print_pdf.h"

#include <cstdint>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <vector>

namespace luxpose::vision {
namespace {

constexpr double kPointsPerMm = 72 / 25.4;
constexpr size_t kPngSignature = 8;

uint32_t BigEndianAt(const std::string& s, size_t at) {
  uint32_t v = 0;
  for (size_t k = 0; k < 4; ++k) v = (v << 8) | static_cast<unsigned char>(s[at + k]);
  return v;
}

// The zlib stream of a PNG's pixels (its IDAT chunks joined): rows each led by a PNG
// filter byte, which PDF's FlateDecode undoes with /Predictor 15. Only an 8-bit gray,
// non-interlaced PNG, as OpenCV writes one of a CV_8UC1 image.
Result<std::string> PngPixelStream(const cv::Mat& gray) {
  std::vector<uchar> encoded;
  if (gray.empty() || gray.type() != CV_8UC1 || !cv::imencode(".png", gray, encoded)) {
    return Internal("the image cannot be encoded as an 8-bit gray PNG");
  }
  const std::string png(encoded.begin(), encoded.end());
  std::string pixels;
  for (size_t at = kPngSignature; at + 12 <= png.size();) {
    const size_t length = BigEndianAt(png, at);
    const std::string type = png.substr(at + 4, 4);
    if (at + 12 + length > png.size()) break;
    if (type == "IHDR" && (png[at + 16] != 8 || png[at + 17] != 0 || png[at + 20] != 0)) {
      return Internal("the PNG encoder wrote another pixel format than 8-bit gray");
    }
    if (type == "IDAT") pixels += png.substr(at + 8, length);
    if (type == "IEND") return pixels;
    at += 12 + length;
  }
  return Internal("the PNG encoder wrote no complete image");
}

std::string Format(const char* format, double a, double b, double c = 0, double d = 0) {
  char text[200];
  std::snprintf(text, sizeof text, format, a, b, c, d);
  return text;
}

// The page's size (turned when only so the image fits), or INVALID_ARGUMENT.
Result<PdfPlacement> Place(const cv::Mat& gray, double dpi, const Page& page) {
  PdfPlacement p{page.width_mm, page.height_mm, gray.cols * 25.4 / dpi,
                 gray.rows * 25.4 / dpi};
  auto fits = [&](double w, double h) {
    return p.image_width_mm <= w && p.image_height_mm <= h;
  };
  if (fits(page.width_mm, page.height_mm)) return p;
  if (fits(page.height_mm, page.width_mm)) {
    std::swap(p.page_width_mm, p.page_height_mm);
    return p;
  }
  return InvalidArgument(Format("the image, %.1f x %.1f mm, does not fit ",
                                p.image_width_mm, p.image_height_mm) +
                         page.name +
                         Format(" (%.1f x %.1f mm) either way; accepted: a "
                                "smaller size or a larger --page",
                                page.width_mm, page.height_mm));
}

}  // namespace

Result<std::string> EncodePdfPage(const cv::Mat& gray, double dpi, const Page& page,
                                  PdfPlacement* placed) {
  LUXPOSE_ASSIGN_OR_RETURN(PdfPlacement p, Place(gray, dpi, page));
  LUXPOSE_ASSIGN_OR_RETURN(std::string pixels, PngPixelStream(gray));
  if (placed) *placed = p;
  const double page_w = p.page_width_mm * kPointsPerMm;
  const double page_h = p.page_height_mm * kPointsPerMm;
  const double w = p.image_width_mm * kPointsPerMm, h = p.image_height_mm * kPointsPerMm;
  const std::string draw = Format("q %.4f 0 0 %.4f %.4f %.4f cm /Im0 Do Q\n", w, h,
                                  (page_w - w) / 2, (page_h - h) / 2);
  const std::string columns = std::to_string(gray.cols);
  const std::vector<std::string> objects = {
      "<< /Type /Catalog /Pages 2 0 R >>", "<< /Type /Pages /Kids [3 0 R] /Count 1 >>",
      "<< /Type /Page /Parent 2 0 R /MediaBox [0 0 " +
          Format("%.4f %.4f", page_w, page_h) +
          "] /Resources << /XObject << /Im0 4 0 R >> >> /Contents 5 0 R >>",
      "<< /Type /XObject /Subtype /Image /Width " + columns + " /Height " +
          std::to_string(gray.rows) +
          " /ColorSpace /DeviceGray /BitsPerComponent 8 /Filter /FlateDecode "
          "/DecodeParms << /Predictor 15 /Colors 1 /BitsPerComponent 8 /Columns " +
          columns + " >> /Length " + std::to_string(pixels.size()) + " >>\nstream\n" +
          pixels + "\nendstream",
      "<< /Length " + std::to_string(draw.size()) + " >>\nstream\n" + draw + "endstream"};
  std::string pdf = "%PDF-1.4\n%\xE2\xE3\xCF\xD3\n";
  std::vector<size_t> offsets;
  for (size_t i = 0; i < objects.size(); ++i) {
    offsets.push_back(pdf.size());
    pdf += std::to_string(i + 1) + " 0 obj\n" + objects[i] + "\nendobj\n";
  }
  const size_t xref = pdf.size();
  pdf += "xref\n0 " + std::to_string(objects.size() + 1) + "\n0000000000 65535 f \n";
  for (size_t offset : offsets) {
    char entry[24];
    std::snprintf(entry, sizeof entry, "%010zu 00000 n \n", offset);
    pdf += entry;
  }
  pdf += "trailer\n<< /Size " + std::to_string(objects.size() + 1) +
         " /Root 1 0 R >>\nstartxref\n" + std::to_string(xref) + "\n%%EOF\n";
  return pdf;
}

}  // namespace luxpose::vision
