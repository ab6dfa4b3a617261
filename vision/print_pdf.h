// A printable as a one-page PDF: the image placed at its true size (from its dpi) in
// the middle of a page of a given paper size. A PDF page is the paper, so a printer's
// "fit to page" has nothing to scale, as it may a bare image.
#pragma once

#include <opencv2/core.hpp>
#include <string>

#include "common/status.h"
#include "vision/board_image.h"

namespace luxpose::vision {

struct PdfPlacement {
  double page_width_mm = 0, page_height_mm = 0;  // turned when the image fits only so
  double image_width_mm = 0, image_height_mm = 0;
};

// `gray` (8-bit, one channel) at `dpi` on `page`, upright or turned to landscape when
// only that fits: the PDF's bytes (the pixels kept losslessly, as PNG keeps them).
// INVALID_ARGUMENT when it fits the page neither way; `placed` says where it went.
Result<std::string> EncodePdfPage(const cv::Mat& gray, double dpi, const Page& page,
                                  PdfPlacement* placed = nullptr);

}  // namespace luxpose::vision
