#include "vision/apriltag_family.h"

extern "C" {
#include <apriltag/apriltag.h>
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

const std::vector<std::string>& AprilTagFamilyNames() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> out;
    for (const FamilyEntry& f : Families()) out.push_back(f.name);
    return out;
  }();
  return names;
}

}  // namespace luxpose::vision
