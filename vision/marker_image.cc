#include "vision/marker_image.h"

#include <opencv2/aruco.hpp>
#include <opencv2/imgproc.hpp>

extern "C" {
#include <apriltag/apriltag.h>
}

#include "vision/apriltag_family.h"

namespace luxpose::vision {
namespace {

cv::Mat AprilTagImage(const Dictionary& dictionary, int id) {
  AprilTagFamilyPtr family = CreateAprilTagFamily(dictionary.family);
  image_u8_t* tag = apriltag_to_image(family.get(), id);
  cv::Mat image(tag->height, tag->width, CV_8UC1, tag->buf, tag->stride);
  cv::Mat out = image.clone();
  image_u8_destroy(tag);
  return out;
}

}  // namespace

Result<cv::Mat> DrawMarkerImage(const Dictionary& dictionary, int id, int px_per_cell) {
  if (id < 0 || id >= dictionary.size) {
    return InvalidArgument("marker id " + std::to_string(id) + " is not in " +
                           dictionary.name + "; accepted: 0 to " +
                           std::to_string(dictionary.size - 1));
  }
  if (px_per_cell < 1 || px_per_cell > 1000) {
    return InvalidArgument("pixels per cell " + std::to_string(px_per_cell) +
                           " is not accepted; accepted: 1 to 1000");
  }
  int side = dictionary.total_cells * px_per_cell;
  cv::Mat out;
  if (dictionary.apriltag) {
    cv::resize(AprilTagImage(dictionary, id), out, cv::Size(side, side), 0, 0,
               cv::INTER_NEAREST);
  } else {
    cv::aruco::drawMarker(cv::aruco::getPredefinedDictionary(dictionary.aruco_id), id,
                          side, out, 1);
  }
  return out;
}

}  // namespace luxpose::vision
