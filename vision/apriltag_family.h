// libapriltag's tag families, by name ("tag36h11", "tagStandard41h12", ...).
#pragma once

#include <memory>
#include <string>
#include <vector>

struct apriltag_family;
struct apriltag_detector;

namespace luxpose::vision {

struct AprilTagFamilyDeleter {
  void operator()(apriltag_family* family) const;
};
using AprilTagFamilyPtr = std::unique_ptr<apriltag_family, AprilTagFamilyDeleter>;

// A new instance of the family `name`; null when libapriltag has no such family.
AprilTagFamilyPtr CreateAprilTagFamily(const std::string& name);

// One instance of a family with its decode table for `bits_corrected`, shared by every
// detector that decodes it: the table is read-only once built, and large (tag36h11 at 2
// bits: about 35 MB), so each camera making its own would cost that much per camera.
// Thread-safe.
class SharedAprilTagFamily {
 public:
  // The family `name` with its table, built on first use and kept while anyone holds
  // it; null when libapriltag has no such family.
  static std::shared_ptr<const SharedAprilTagFamily> Get(const std::string& name,
                                                         int bits_corrected);
  // Adds the family to `detector`, which decodes with the shared table.
  void AddTo(apriltag_detector* detector) const;
  // Takes every family back out of `detector`: call before destroying it, since
  // libapriltag frees the tables of the families a destroyed detector holds.
  static void RemoveAll(apriltag_detector* detector);

  ~SharedAprilTagFamily();
  SharedAprilTagFamily(const SharedAprilTagFamily&) = delete;
  SharedAprilTagFamily& operator=(const SharedAprilTagFamily&) = delete;

 private:
  SharedAprilTagFamily(AprilTagFamilyPtr family, int bits_corrected);

  AprilTagFamilyPtr family_;
  const int bits_corrected_;
};

// Every family name libapriltag 3.3 ships, in its documentation's order.
const std::vector<std::string>& AprilTagFamilyNames();

}  // namespace luxpose::vision
