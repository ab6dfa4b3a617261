// libapriltag's tag families, by name ("tag36h11", "tagStandard41h12", ...).
#pragma once

#include <memory>
#include <string>
#include <vector>

struct apriltag_family;

namespace luxpose::vision {

struct AprilTagFamilyDeleter {
  void operator()(apriltag_family* family) const;
};
using AprilTagFamilyPtr = std::unique_ptr<apriltag_family, AprilTagFamilyDeleter>;

// A new instance of the family `name`; null when libapriltag has no such family.
AprilTagFamilyPtr CreateAprilTagFamily(const std::string& name);

// Every family name libapriltag 3.3 ships, in its documentation's order.
const std::vector<std::string>& AprilTagFamilyNames();

}  // namespace luxpose::vision
