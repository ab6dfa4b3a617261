// FrameSource: the frames of a camera, a stream or a recording, read through
// cv::VideoCapture: a device index ("0"), /dev/videoN, an RTSP or HTTP URL, a GStreamer
// pipeline, a video file or an image sequence ("dir/img_%04d.png"): whatever
// VideoCapture opens.
//
// One reader at a time: not safe from several threads.
#pragma once

#include <memory>
#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>
#include <string>

#include "common/status.h"

namespace luxpose::vision {

class FrameSource {
 public:
  // An all-digits spec is a device index, anything else goes to VideoCapture as it
  // is. FAILED_PRECONDITION when nothing opens it.
  static Result<std::unique_ptr<FrameSource>> Open(const std::string& spec);

  // The next frame as the source gives it (BGR or gray). OUT_OF_RANGE when there is
  // none: a recording has ended, or a camera or stream has stopped.
  Result<cv::Mat> Next();
  // Skips `n` frames, as Next would read them.
  Status Skip(int n);
  // For a live source, drops the frames its driver queued while nobody read (OpenCV
  // asks V4L2 for kQueuedFrames), so that the next frame is taken after the call; for a
  // recording, nothing.
  void DropQueued();

  // A video file or an image sequence (it knows its frame count), not a live source.
  bool recorded() const { return frame_count_ > 0; }
  // A recording's frames in all; 0 for a live source.
  int frame_count() const { return frame_count_; }
  // The VideoCapture backend that opened it ("FFMPEG", "V4L2", "GSTREAMER", ...).
  std::string backend() const { return capture_.getBackendName(); }
  // Frames read or skipped so far.
  int frames_read() const { return frames_read_; }
  const std::string& spec() const { return spec_; }

  static constexpr int kQueuedFrames = 4;

 private:
  FrameSource(std::string spec, int frame_count, cv::VideoCapture capture)
      : spec_(std::move(spec)), frame_count_(frame_count), capture_(std::move(capture)) {}

  std::string spec_;
  int frame_count_ = 0;
  cv::VideoCapture capture_;
  int frames_read_ = 0;
};

}  // namespace luxpose::vision
