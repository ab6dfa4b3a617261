#include "vision/apriltag_family.h"

#include <map>
#include <mutex>
#include <utility>

extern "C" {
#include <apriltag/apriltag.h>
#include <apriltag/common/zarray.h>
#include <apriltag/tag16h5.h>
#include <apriltag/tag25h9.h>
#include <apriltag/tag36h10.h>
#include <apriltag/tag36h11.h>
#include <apriltag/tagCircle21h7.h>
#include <apriltag/tagCircle49h12.h>
#include <apriltag/tagCustom48h12.h>
#include <apriltag/tagStandard41h12.h>
#include <apriltag/tagStandard52h13.h>
}

namespace luxpose::vision {
namespace {

struct FamilyEntry {
  const char* name;
  apriltag_family_t* (*create)();
  void (*destroy)(apriltag_family_t*);
};

const std::vector<FamilyEntry>& Families() {
  static const std::vector<FamilyEntry> families = {
      {"tag36h11", tag36h11_create, tag36h11_destroy},
      {"tag25h9", tag25h9_create, tag25h9_destroy},
      {"tag16h5", tag16h5_create, tag16h5_destroy},
      {"tag36h10", tag36h10_create, tag36h10_destroy},
      {"tagStandard41h12", tagStandard41h12_create, tagStandard41h12_destroy},
      {"tagStandard52h13", tagStandard52h13_create, tagStandard52h13_destroy},
      {"tagCircle21h7", tagCircle21h7_create, tagCircle21h7_destroy},
      {"tagCircle49h12", tagCircle49h12_create, tagCircle49h12_destroy},
      {"tagCustom48h12", tagCustom48h12_create, tagCustom48h12_destroy},
  };
  return families;
}

const FamilyEntry* Find(const std::string& name) {
  for (const FamilyEntry& f : Families()) {
    if (name == f.name) return &f;
  }
  return nullptr;
}

}  // namespace

void AprilTagFamilyDeleter::operator()(apriltag_family* family) const {
  if (family == nullptr) return;
  // Each family has its own destroy function; find it by the name the family carries.
  if (const FamilyEntry* f = Find(family->name)) f->destroy(family);
}

AprilTagFamilyPtr CreateAprilTagFamily(const std::string& name) {
  const FamilyEntry* f = Find(name);
  return AprilTagFamilyPtr(f ? f->create() : nullptr);
}

SharedAprilTagFamily::SharedAprilTagFamily(AprilTagFamilyPtr family, int bits_corrected)
    : family_(std::move(family)), bits_corrected_(bits_corrected) {
  // libapriltag builds a family's table when a detector first adds it; this detector
  // lets go of the family before it goes, so that the table stays.
  apriltag_detector_t* builder = apriltag_detector_create();
  apriltag_detector_add_family_bits(builder, family_.get(), bits_corrected_);
  RemoveAll(builder);
  apriltag_detector_destroy(builder);
}

SharedAprilTagFamily::~SharedAprilTagFamily() {
  // Removing a family from a detector frees its table (whether the detector held it).
  apriltag_detector_t* remover = apriltag_detector_create();
  apriltag_detector_remove_family(remover, family_.get());
  apriltag_detector_destroy(remover);
}

std::shared_ptr<const SharedAprilTagFamily> SharedAprilTagFamily::Get(
    const std::string& name, int bits_corrected) {
  static std::mutex mu;
  static std::map<std::pair<std::string, int>, std::weak_ptr<const SharedAprilTagFamily>>
      shared;
  std::lock_guard lock(mu);
  std::weak_ptr<const SharedAprilTagFamily>& entry = shared[{name, bits_corrected}];
  if (auto held = entry.lock()) return held;
  AprilTagFamilyPtr family = CreateAprilTagFamily(name);
  if (!family) return nullptr;
  std::shared_ptr<const SharedAprilTagFamily> made(
      new SharedAprilTagFamily(std::move(family), bits_corrected));
  entry = made;
  return made;
}

void SharedAprilTagFamily::AddTo(apriltag_detector* detector) const {
  // The table is built, so libapriltag only adds the family to the detector's list.
  apriltag_detector_add_family_bits(detector, family_.get(), bits_corrected_);
}

void SharedAprilTagFamily::RemoveAll(apriltag_detector* detector) {
  zarray_clear(detector->tag_families);
}

const std::vector<std::string>& AprilTagFamilyNames() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> out;
    for (const FamilyEntry& f : Families()) out.push_back(f.name);
    return out;
  }();
  return names;
}

}  // namespace luxpose::vision
