#include "rig/scenes.h"

namespace luxpose::rig {

cv::Mat EightMarkersOfSide(const RigScene& scene, double side_px) {
  const double z = scene.intrinsics.fx * scene.marker_mm / side_px;
  RigScene one = scene;
  cv::Mat frame;
  int id = 1;
  for (double u : {-0.6, -0.2, 0.2, 0.6}) {
    for (double v : {-0.3, 0.3}) {
      one.marker_id = id++;
      cv::RNG rng(id);
      cv::Mat marker = RenderFrame(one, {u * z, v * z, z}, Light{150, true}, rng);
      frame = frame.empty() ? marker : cv::min(frame, marker);
    }
  }
  return frame;
}

RigScene TiltScene() {
  RigScene scene;
  scene.intrinsics = {1000, 1000, 960, 540, {}, 1920, 1080};
  scene.quiet_zone_cells = 2;
  return scene;
}

std::vector<TiltedFrame> TiltedFrames(int angle_deg) {
  std::vector<TiltedFrame> frames;
  for (int id : {0, 17, 54, 101, 200}) {
    for (double sign : {-1.0, 1.0}) {
      RigScene scene = TiltScene();
      scene.marker_id = id;
      scene.yaw_deg = sign * angle_deg;
      for (double z : {500.0, 900.0}) {
        for (double x : {-0.3 * z, 0.0, 0.3 * z}) {
          MarkerPlacement where{x + id * 0.1, 0.1 * z - id * 0.05, z};
          cv::RNG rng(id + angle_deg);
          frames.push_back({RenderFrame(scene, where, Light{150, true}, rng), id, z});
        }
      }
    }
  }
  return frames;
}

}  // namespace luxpose::rig
