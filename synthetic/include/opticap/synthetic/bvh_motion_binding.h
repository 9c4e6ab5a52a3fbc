#pragma once
// Driving a subject (subject.h) with a BVH motion: the BVH's joint rotations
// retargeted onto the subject's skeleton, so its markers and body follow the
// recorded movement.
//
// Matching. Every joint of the subject that can move (all but kFixed ones)
// needs a BVH joint: the one with the same name, or else the one whose name
// equals it when a namespace prefix up to the last ':' is dropped
// ("mixamorig:LeftArm") and case, '_' and blanks are ignored. A subject
// joint without one, or with several loose candidates, is an error naming
// every such joint. The subject's own joint names (CMU's) therefore bind a
// CMU BVH file and any file opticap wrote for the subject. Fixed subject
// joints (End Sites) follow their parents. BVH joints that no subject joint
// took (End Sites aside) are ignored and listed.
//
// Retargeting. Both skeletons have identity world rotations in their rest
// poses, but their bones may point differently there (CMU's legs splay, the
// subject's hang straight). For a subject joint i bound to BVH joint b(i),
// with exactly one child c that is bound too and both rest bones i→c and
// b(i)→b(c) of non-zero length, A_i is the smallest rotation turning the
// subject's rest bone direction into the BVH's; A_i = I for roots, for joints
// with several or no children and where a bone has no length. Per frame,
// with Q^B the BVH's world rotations,
//   Q_i = Q^B_b(i) · A_i      (subject world rotation; fixed joints: Q_parent)
//   R_i = Q_parent(i)ᵀ · Q_i  (subject local rotation)
// so every bound bone points where the BVH's does. Local translations are
// the subject's offsets; a root takes the world position of its BVH joint,
// times the root scale. The result is a general rotation per joint: it is
// not projected onto the subject's hinge and universal axes or limits.

#include <filesystem>
#include <string>
#include <vector>

#include "opticap/core/motion.h"
#include "opticap/io/bvh_file.h"
#include "opticap/io/bvh_motion.h"
#include "opticap/synthetic/subject.h"

namespace opticap::synthetic {

struct BvhBindingOptions {
  // The file's units and up axis. The default, centimetres and Y up, is what
  // io::WriteBvh writes by default.
  io::BvhImportOptions import;
  // Ignore import.metres_per_unit and take GuessBvhMetresPerUnit's.
  bool guess_metres_per_unit = false;
  // Scale the root's translation by the subject's rest-pose root height over
  // the BVH's (each measured above its lowest joint), so a BVH performer of
  // another size moves the subject as far as its legs carry it.
  bool scale_root_translation = false;

  void Check() const;  // throws core::Error
};

// The subject's motion, at the BVH's rate. Throws core::Error when joints do
// not match (see above) or the options are invalid; ignored_bvh_joints, when
// given, receives the names of the BVH joints no subject joint took.
core::Motion MotionForSubject(const Subject& subject, const io::BvhFile& bvh, const BvhBindingOptions& options = {},
                              std::vector<std::string>* ignored_bvh_joints = nullptr);

// The same from a file; errors are core::FileError naming it.
core::Motion MotionForSubject(const Subject& subject, const std::filesystem::path& bvh_path,
                              const BvhBindingOptions& options = {},
                              std::vector<std::string>* ignored_bvh_joints = nullptr);

// The same for a BVH read from `source` (named in errors, as core::FileError),
// Y up, in metres_per_unit (0: GuessBvhMetresPerUnit), root not scaled.
core::Motion MotionForSubject(const Subject& subject, const io::BvhFile& bvh, const std::filesystem::path& source,
                              double metres_per_unit, std::vector<std::string>* ignored_bvh_joints = nullptr);

// The factor scale_root_translation applies.
double BvhRootTranslationScale(const Subject& subject, const io::BvhFile& bvh, const io::BvhImportOptions& import);

// BVH files do not state their units. The guess: of millimetres, centimetres,
// decimetres, inches, CMU's ASF unit (0.0254 / 0.45 m, what CMU's BVH
// conversions keep) and metres, the unit that makes the rest skeleton's
// extent along `up_axis` (End Sites included) closest to a 1.7 m person's,
// by ratio. Throws core::Error when the skeleton has no extent along it.
double GuessBvhMetresPerUnit(const io::BvhFile& bvh, io::BvhUpAxis up_axis = io::BvhUpAxis::kY);

}  // namespace opticap::synthetic
