#include "rig/board_views.h"

#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "vision/lens.h"

namespace luxpose::rig {
namespace {

constexpr int kSupersample = 2;
constexpr double kBackground = 0.45;  // albedo around the board

// The board's printed extent, its one-square white margin included, mm.
cv::Size2d BoardExtentMm(const vision::BoardSpec& b) {
  return {(b.squares_x + 2) * b.square_mm, (b.squares_y + 2) * b.square_mm};
}

// Normalized image coordinates (x/z, y/z) of every pixel centre of `in`'s frame.
cv::Mat NormalizedRays(const Intrinsics& in) {
  std::vector<cv::Point2f> pixels;
  pixels.reserve(static_cast<size_t>(in.width) * in.height);
  for (int v = 0; v < in.height; ++v) {
    for (int u = 0; u < in.width; ++u) pixels.emplace_back(float(u), float(v));
  }
  const vision::Lens lens = vision::Lens::Of(in);
  std::vector<cv::Point2f> rays;
  if (lens.fisheye) {
    cv::fisheye::undistortPoints(pixels, rays, lens.camera_matrix, lens.distortion);
  } else {
    cv::undistortPoints(pixels, rays, lens.camera_matrix, lens.distortion, cv::noArray(),
                        cv::noArray(), cv::TermCriteria(cv::TermCriteria::COUNT, 20, 0));
  }
  return cv::Mat(rays, true).reshape(2, in.height);
}

// Board plane (mm, centre at 0) to normalized image coordinates.
cv::Matx33d BoardToImage(const BoardPose& pose) {
  cv::Matx33d rx, ry;
  cv::Rodrigues(cv::Vec3d(pose.tilt_x_deg * CV_PI / 180, 0, 0), rx);
  cv::Rodrigues(cv::Vec3d(0, pose.tilt_y_deg * CV_PI / 180, 0), ry);
  cv::Matx33d r = ry * rx;
  return {r(0, 0),   r(0, 1), pose.x_mm, r(1, 0),  r(1, 1),
          pose.y_mm, r(2, 0), r(2, 1),   pose.z_mm};
}

}  // namespace

std::vector<BoardPose> SpreadBoardPoses(const Intrinsics& in,
                                        const vision::BoardSpec& board, int count) {
  cv::Size2d extent = BoardExtentMm(board);
  // The distance at which the board spans 55% of the frame's width or height.
  double z = std::max(in.fx * extent.width / (0.55 * in.width),
                      in.fy * extent.height / (0.55 * in.height));
  std::vector<BoardPose> poses;
  for (int i = 0; i < count; ++i) {
    double a = 2 * CV_PI * i / count;
    BoardPose p;
    p.tilt_x_deg = 30 * std::sin(a);
    p.tilt_y_deg = 30 * std::cos(a);
    p.z_mm = z * (1.0 + 0.15 * std::sin(3 * a));
    // Off centre by up to a tenth of the frame, towards the corners in turn.
    p.x_mm = 0.1 * in.width / in.fx * p.z_mm * std::cos(2 * a);
    p.y_mm = 0.1 * in.height / in.fy * p.z_mm * std::sin(2 * a);
    poses.push_back(p);
  }
  return poses;
}

cv::Mat RenderBoardView(const Intrinsics& in, const vision::BoardSpec& board,
                        const BoardPose& pose, bool ideal, cv::RNG& rng) {
  // The printed board at about the resolution it is seen at, supersampled.
  double px_per_mm = std::clamp(kSupersample * in.fx / pose.z_mm, 3.0, 90.0);
  cv::Mat texture = *vision::DrawBoard(board, px_per_mm * 25.4);
  texture.convertTo(texture, CV_32F, 1.0 / 255);
  double tex_px_per_mm = texture.cols / BoardExtentMm(board).width;

  cv::Mat rays = NormalizedRays(in);
  cv::Matx33d to_board = BoardToImage(pose).inv();
  cv::Mat map(rays.size(), CV_32FC2);
  for (int v = 0; v < rays.rows; ++v) {
    for (int u = 0; u < rays.cols; ++u) {
      cv::Vec2f ray = rays.at<cv::Vec2f>(v, u);
      cv::Vec3d b = to_board * cv::Vec3d(ray[0], ray[1], 1);
      cv::Vec2f& m = map.at<cv::Vec2f>(v, u);
      if (b[2] <= 0) {
        m = cv::Vec2f(-1e6f, -1e6f);
        continue;
      }
      m[0] = float(b[0] / b[2] * tex_px_per_mm + texture.cols / 2.0 - 0.5);
      m[1] = float(b[1] / b[2] * tex_px_per_mm + texture.rows / 2.0 - 0.5);
    }
  }
  // Supersampled: each output pixel averages a 2x2 grid of samples.
  cv::Mat fine_map, albedo, image;
  cv::resize(map, fine_map, map.size() * kSupersample, 0, 0, cv::INTER_LINEAR);
  cv::remap(texture, albedo, fine_map, cv::noArray(), cv::INTER_LINEAR,
            cv::BORDER_CONSTANT, kBackground);
  cv::resize(albedo, image, map.size(), 0, 0, cv::INTER_AREA);
  image = 20 + 210 * image;
  if (!ideal) {
    cv::GaussianBlur(image, image, cv::Size(0, 0), 0.7);
    cv::Mat noise(image.size(), CV_32F);
    rng.fill(noise, cv::RNG::NORMAL, 0, 2.0);
    image += noise;
  }
  image.convertTo(image, CV_8U);
  return image;
}

}  // namespace luxpose::rig
