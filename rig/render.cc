#include "rig/render.h"

#include <cmath>
#include <opencv2/aruco.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "vision/dictionary.h"
#include "vision/lens.h"
#include "vision/marker_image.h"

namespace luxpose::rig {
namespace {

constexpr int kSupersample = 2;
constexpr int kTexelsPerCell = 48;

// Projects the corners of a square of `side` mm centred at `where` (rotated by yaw)
// into the supersampled image.
std::vector<cv::Point2f> ProjectSquare(const RigScene& scene,
                                       const MarkerPlacement& where, double side) {
  const Intrinsics& in = scene.intrinsics;
  double h = side / 2, yaw = scene.yaw_deg * CV_PI / 180;
  std::vector<cv::Point3d> pts;
  for (auto [u, v] : {std::pair{-h, -h}, {h, -h}, {h, h}, {-h, h}}) {
    // Image rows grow downwards: (u, v) = (-h, -h) is the top-left corner.
    pts.emplace_back(where.x_mm + u * std::cos(yaw), where.y_mm + v,
                     where.z_mm + u * std::sin(yaw));
  }
  // The supersampled image's camera. Pixel centres sit at whole coordinates in both
  // images, so a coarse pixel's centre x is the fine (x + 0.5) * S - 0.5.
  Intrinsics fine = in;
  for (double* v : {&fine.fx, &fine.fy}) *v *= kSupersample;
  for (double* v : {&fine.cx, &fine.cy}) *v = (*v + 0.5) * kSupersample - 0.5;
  const vision::Lens lens = vision::Lens::Of(fine);
  const cv::Vec3d none(0, 0, 0);
  std::vector<cv::Point2d> img;
  if (lens.fisheye) {
    cv::fisheye::projectPoints(pts, img, none, none, lens.camera_matrix, lens.distortion);
  } else {
    cv::projectPoints(pts, none, none, lens.camera_matrix, lens.distortion, img);
  }
  return {img.begin(), img.end()};
}

// Warps `texture` (albedo 0..1) onto the quad and composites it over `albedo`. A
// texture much larger than the quad is first area-averaged down to the quad's size, so
// that edges land where they should instead of where a bilinear sample happens to fall.
void Paste(cv::Mat texture, const std::vector<cv::Point2f>& quad, cv::Mat& albedo) {
  double side = 0;
  for (int k = 0; k < 4; ++k) side += cv::norm(quad[k] - quad[(k + 1) % 4]) / 4;
  if (texture.cols > 1.5 * side && side >= 8) {
    cv::resize(texture, texture, cv::Size(), side / texture.cols, side / texture.rows,
               cv::INTER_AREA);
  }
  // The texture's outer edges (half a texel beyond its corner texels' centres) go on
  // the quad's corners.
  float w = texture.cols - 0.5f, h = texture.rows - 0.5f;
  std::vector<cv::Point2f> src = {{-0.5f, -0.5f}, {w, -0.5f}, {w, h}, {-0.5f, h}};
  cv::Mat homography = cv::getPerspectiveTransform(src, quad);
  cv::Mat warped, mask;
  cv::warpPerspective(texture, warped, homography, albedo.size(), cv::INTER_LINEAR,
                      cv::BORDER_CONSTANT, 0);
  cv::warpPerspective(cv::Mat::ones(texture.size(), CV_32F), mask, homography,
                      albedo.size(), cv::INTER_LINEAR, cv::BORDER_CONSTANT, 0);
  albedo = albedo.mul(1 - mask) + warped.mul(mask);
}

cv::Mat Background(cv::Size size, cv::RNG& rng) {
  cv::Mat coarse(size.height / 24 + 2, size.width / 24 + 2, CV_32F);
  rng.fill(coarse, cv::RNG::UNIFORM, 0.25, 0.75);
  cv::Mat smooth;
  cv::resize(coarse, smooth, size, 0, 0, cv::INTER_CUBIC);
  cv::Mat fine(size, CV_32F);
  rng.fill(fine, cv::RNG::NORMAL, 0, 0.04);
  cv::GaussianBlur(fine, fine, cv::Size(0, 0), 1.5);
  return smooth + fine;
}

// The marker with its quiet zone, and the dictionary it is drawn from.
cv::Mat MarkerTexture(const RigScene& scene, vision::Dictionary* dict) {
  *dict = *vision::FindDictionary(scene.dictionary);
  cv::Mat marker = *vision::DrawMarkerImage(*dict, scene.marker_id, kTexelsPerCell);
  int margin = static_cast<int>(std::lround(scene.quiet_zone_cells * kTexelsPerCell));
  cv::Mat padded;
  cv::copyMakeBorder(marker, padded, margin, margin, margin, margin, cv::BORDER_CONSTANT,
                     255);
  padded.convertTo(padded, CV_32F, 1.0 / 255);
  return padded;
}

}  // namespace

cv::Mat RenderFrame(const RigScene& scene, const MarkerPlacement& where,
                    const Light& light, cv::RNG& rng) {
  const Intrinsics& in = scene.intrinsics;
  cv::Mat image = Background(cv::Size(in.width, in.height), rng);

  if (where.present) {
    // Only the part and its marker are rendered supersampled, inside their bounding box.
    vision::Dictionary dict;
    cv::Mat texture = MarkerTexture(scene, &dict);
    double cell_mm = scene.marker_mm / dict.border_cells;
    auto part_quad = ProjectSquare(scene, where, scene.marker_mm * scene.part_sides);
    auto marker_quad = ProjectSquare(
        scene, where, cell_mm * (dict.total_cells + 2 * scene.quiet_zone_cells));
    cv::Rect box = cv::boundingRect(part_quad) | cv::boundingRect(marker_quad);
    cv::Rect roi(box.x / kSupersample - 1, box.y / kSupersample - 1,
                 box.width / kSupersample + 3, box.height / kSupersample + 3);
    roi &= cv::Rect(0, 0, in.width, in.height);
    if (roi.area() > 0) {
      cv::Mat albedo;
      cv::resize(image(roi), albedo, roi.size() * kSupersample, 0, 0, cv::INTER_LINEAR);
      cv::Point2f origin(static_cast<float>(roi.x * kSupersample),
                         static_cast<float>(roi.y * kSupersample));
      for (auto* quad : {&part_quad, &marker_quad}) {
        for (auto& p : *quad) p -= origin;
      }
      cv::Mat part(8, 8, CV_32F, cv::Scalar(130.0 / 255));
      Paste(part, part_quad, albedo);
      Paste(texture, marker_quad, albedo);
      cv::resize(albedo, image(roi), roi.size(), 0, 0, cv::INTER_AREA);
    }
  }

  if (light.ideal) {
    image.convertTo(image, CV_8U, 255);
    return image;
  }

  double dim = std::sqrt(40.0 / std::max(light.lux, 1.0));
  double white = 255 * std::pow(light.lux / 100, 0.8);
  double black = 8 + 0.04 * white;
  image = black + (white - black) * image;
  double focus = 3.0 * std::exp(-light.frame_in_stop / 2.0);
  double blur = std::sqrt(std::pow(0.8 + 1.2 * dim, 2) + focus * focus);
  cv::GaussianBlur(image, image, cv::Size(0, 0), blur);
  cv::Mat noise(image.size(), CV_32F);
  rng.fill(noise, cv::RNG::NORMAL, 0, 1.5 + 5.0 * dim);
  image += noise;
  image.convertTo(image, CV_8U);  // rounds and clips to 0..255
  return image;
}

}  // namespace luxpose::rig
