#include "vision/frame_source.h"

#include <algorithm>
#include <cctype>

namespace luxpose::vision {

Result<std::unique_ptr<FrameSource>> FrameSource::Open(const std::string& spec) {
  const bool index = !spec.empty() && std::all_of(spec.begin(), spec.end(), [](char c) {
    return std::isdigit(static_cast<unsigned char>(c));
  });
  cv::VideoCapture capture;
  if (index && spec.size() < 6) {
    capture.open(std::stoi(spec));
  } else if (!spec.empty()) {
    capture.open(spec);
  }
  if (!capture.isOpened()) {
    return FailedPrecondition(
        "OpenCV's VideoCapture opened nothing at '" + spec +
        "': give a camera index (0), "
        "/dev/videoN, an RTSP or HTTP URL, a GStreamer pipeline, a video file or an "
        "image sequence (dir/img_%04d.png)");
  }
  const double count = capture.get(cv::CAP_PROP_FRAME_COUNT);
  const int frames = count >= 1 && count < 1e9 ? static_cast<int>(count) : 0;
  return std::unique_ptr<FrameSource>(new FrameSource(spec, frames, std::move(capture)));
}

Result<cv::Mat> FrameSource::Next() {
  cv::Mat frame;
  if (!capture_.read(frame) || frame.empty()) {
    return OutOfRange("'" + spec_ + "' gave no frame after " +
                      std::to_string(frames_read_) +
                      (recorded() ? " (the recording ended)" : " (the source stopped)"));
  }
  ++frames_read_;
  return frame;
}

Status FrameSource::Skip(int n) {
  for (int i = 0; i < n; ++i) LUXPOSE_RETURN_IF_ERROR(Next().status());
  return Status::Ok();
}

void FrameSource::DropQueued() {
  if (recorded()) return;
  for (int i = 0; i < kQueuedFrames; ++i) {
    if (!capture_.grab()) return;
  }
}

}  // namespace luxpose::vision
