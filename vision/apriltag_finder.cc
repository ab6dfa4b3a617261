#include "vision/apriltag_finder.h"

#include <cmath>

extern "C" {
#include <apriltag/apriltag.h>
}

namespace luxpose::vision {

// One libapriltag detector, decoding with the family's shared table.
struct AprilTagFinder::Slot {
  std::shared_ptr<const SharedAprilTagFamily> family;
  apriltag_detector_t* detector = nullptr;
  ~Slot() {
    if (detector == nullptr) return;
    SharedAprilTagFamily::RemoveAll(detector);  // the table is not this detector's
    apriltag_detector_destroy(detector);
  }
};

namespace {

// Codes within `bits` of one code of `nbits`: 1 + C(n, 1) + ... + C(n, bits).
double Ball(int nbits, int bits) {
  double total = 1, term = 1;
  for (int k = 1; k <= bits; ++k) {
    term *= static_cast<double>(nbits - k + 1) / k;
    total += term;
  }
  return total;
}

// The most bit errors (0 to 2) to correct such that a random quad decodes as some tag in
// one of its four turns with a chance of at most 1e-3, and the decode table (each code
// within that many bits, three entries of 16 bytes per code) takes at most 40 MB.
int BitsCorrected(const Dictionary& family) {
  for (int bits = 2; bits > 0; --bits) {
    double codes = static_cast<double>(family.size);
    double table_bytes = codes * Ball(family.data_bits, bits) * 3 * 16;
    double false_match =
        4 * codes * Ball(family.data_bits, bits) / std::pow(2.0, family.data_bits);
    if (false_match <= 1e-3 && table_bytes <= 40e6) return bits;
  }
  return 0;
}

}  // namespace

float QuadDecimateFor(int width) { return width >= 1280 ? 2 : 1; }

AprilTagSettings DefaultAprilTagSettings(const Dictionary& family, int width) {
  AprilTagSettings s;
  s.quad_decimate = QuadDecimateFor(width);
  s.bits_corrected = BitsCorrected(family);
  // tag16h5's codes are only 5 bits apart: even uncorrected, faint decodes of plain
  // texture match one.
  if (family.min_hamming < 7) s.min_decision_margin = 30;
  return s;
}

AprilTagFinder::AprilTagFinder(std::string family, const AprilTagSettings& settings)
    : family_(std::move(family)), settings_(settings) {}

AprilTagFinder::~AprilTagFinder() = default;

Result<std::unique_ptr<AprilTagFinder>> AprilTagFinder::Make(
    const std::string& family, const AprilTagSettings& settings) {
  if (!CreateAprilTagFamily(family)) {
    return InvalidArgument("AprilTag family " + family + " is not one libapriltag ships");
  }
  std::unique_ptr<AprilTagFinder> finder(new AprilTagFinder(family, settings));
  finder->Release(finder->Acquire());  // the first detector, made now rather than later
  return finder;
}

std::unique_ptr<AprilTagFinder::Slot> AprilTagFinder::Acquire() const {
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (!idle_.empty()) {
      auto slot = std::move(idle_.back());
      idle_.pop_back();
      return slot;
    }
  }
  auto slot = std::make_unique<Slot>();
  slot->family = SharedAprilTagFamily::Get(family_, settings_.bits_corrected);
  slot->detector = apriltag_detector_create();
  slot->detector->quad_decimate = settings_.quad_decimate;
  slot->detector->quad_sigma = settings_.quad_sigma;
  slot->detector->refine_edges = settings_.refine_edges;
  slot->detector->decode_sharpening = settings_.decode_sharpening;
  slot->detector->nthreads = settings_.threads;
  slot->family->AddTo(slot->detector);
  return slot;
}

void AprilTagFinder::Release(std::unique_ptr<Slot> slot) const {
  std::lock_guard<std::mutex> lock(mu_);
  idle_.push_back(std::move(slot));
}

std::vector<TagCorners> AprilTagFinder::Find(const cv::Mat& gray) const {
  return Find(gray, settings_.quad_decimate);
}

std::vector<TagCorners> AprilTagFinder::Find(const cv::Mat& gray, float decimate) const {
  CV_Assert(gray.type() == CV_8UC1);
  image_u8_t image{gray.cols, gray.rows, static_cast<int32_t>(gray.step[0]), gray.data};
  std::unique_ptr<Slot> slot = Acquire();
  slot->detector->quad_decimate = decimate;  // the slot is this call's alone
  zarray_t* found = apriltag_detector_detect(slot->detector, &image);
  Release(std::move(slot));
  std::vector<TagCorners> out;
  for (int i = 0; i < zarray_size(found); ++i) {
    apriltag_detection_t* det = nullptr;
    zarray_get(found, i, &det);
    if (det->decision_margin < settings_.min_decision_margin) continue;
    TagCorners tag;
    tag.id = det->id;
    tag.decision_margin = det->decision_margin;
    // libapriltag's corners wrap counter-clockwise from the bottom-left of the tag as
    // apriltag_to_image draws it. (OpenCV's DICT_APRILTAG_* codes are the same tags
    // turned 180 degrees: its aruco module starts at the drawn bottom-right.)
    // libapriltag puts a pixel's centre at (i + 0.5, j + 0.5), OpenCV at (i, j).
    for (int k : {3, 2, 1, 0}) {
      tag.corners.emplace_back(static_cast<float>(det->p[k][0] - 0.5),
                               static_cast<float>(det->p[k][1] - 0.5));
    }
    out.push_back(std::move(tag));
  }
  apriltag_detections_destroy(found);
  return out;
}

}  // namespace luxpose::vision
