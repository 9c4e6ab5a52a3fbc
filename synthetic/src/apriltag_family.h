#pragma once
// A libapriltag family created by name and destroyed with the function
// libapriltag pairs with it (internal to synthetic).

#include <memory>
#include <string_view>

#include <apriltag/apriltag.h>

namespace opticap::synthetic::internal {

struct AprilTagFamilyDeleter {
  void (*destroy)(apriltag_family_t*) = nullptr;
  void operator()(apriltag_family_t* family) const {
    if (family != nullptr && destroy != nullptr) destroy(family);
  }
};
using AprilTagFamilyPtr = std::unique_ptr<apriltag_family_t, AprilTagFamilyDeleter>;

// The family libapriltag names `name` ("tag36h11", …); throws core::Error
// for a name libapriltag does not ship.
AprilTagFamilyPtr CreateAprilTagFamily(std::string_view name);

}  // namespace opticap::synthetic::internal
