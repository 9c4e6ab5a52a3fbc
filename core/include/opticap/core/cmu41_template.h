#pragma once
// The built-in templates, all on one CMU-like skeleton and body of capsules:
// the CMU 41-marker set ("cmu41"); the HDM05 suit — the CMU labels, placed as
// the HDM05 takes place them, in their order ("hdm05"); and Vicon's Plug-in
// Gait full-body set of 39 markers, labelled as Plug-in Gait labels them
// ("generic"), for captures from other systems. The synthetic subject is the
// cmu41 template (synthetic/subject.h).
//
// Frames. World Z up, metres. In the T-pose (the skeleton's reference pose,
// every local rotation the identity) the subject stands on the floor at the
// origin (soles on z = 0, pelvis above x = y = 0), faces −Y, and has its
// left side toward +X: arms horizontal sideways with the palms down, legs
// straight down. This is how the CMU captures lie (85_02.c3d and its
// neighbours), and −Y is what the BVH writer turns into a Y-up file's +Z
// forward. Every joint frame is parallel to the world in the T-pose, so in
// every joint's own frame x points to the subject's left, y backward and z up
// (in the T-pose).
//
// Joints carry CMU BVH names (Hips, LowerBack, Spine, Spine1, Neck, Neck1,
// Head, Left/RightShoulder, …Arm, …ForeArm, …Hand, …UpLeg, …Leg, …Foot,
// …ToeBase) plus End Sites as fixed joints named "<Parent>/EndSite" (the BVH
// writer writes them as End Sites). Types, axes and limits (angle
// conventions in synthetic/joint_angles.h; positive angles named for the
// left side):
//   Hips            free root, no limits
//   LowerBack, Spine, Spine1, Neck, Neck1, Head
//                   ball, ZXY: x = flexion (forward bend) +, y = lateral
//                   bend, z = axial rotation
//   *UpLeg (hip)    ball, XYZ: x = extension + / flexion −, y = adduction +
//                   (left side), z = axial rotation
//   *Leg (knee)     hinge about +x: flexion 0..150°
//   *Foot (ankle)   universal: about +x plantarflexion + (−30..50°), then
//                   about ±y inversion + (−20..30°)
//   *ToeBase        hinge about +x: toe flexion +, extension − (−60..30°)
//   *Shoulder (clavicle), *Arm (shoulder)
//                   ball, YZX: y = elevation (left: − raises the arm, +90°
//                   hangs it down), z = horizontal flexion − / extension +
//                   (left), x = axial rotation
//   *ForeArm (elbow) universal: about ∓z (left −z, right +z) flexion
//                   0..150°, the forearm swinging forward in the T-pose, then
//                   about ±x, its own long axis, pronation + (−90..90°; the
//                   T-pose has the palm down)
//   *Hand (wrist)   universal: about ±y flexion + (−70..80°), then about ±z
//                   ulnar deviation + (−20..35°)
// Right-side joints mirror the left ones (x → −x): their ball-joint y and z
// limits are negated, their hinge and universal axes chosen so that positive
// angles mean the same movement on both sides.
//
// Every length (offsets, capsules, marker positions) scales with the
// subject's height; the marker radius does not.

#include <array>
#include <string_view>

#include "opticap/core/body_template.h"

namespace opticap::core {

// The 41 labels of the CMU marker set, in the order of the CMU C3D files
// (without their "<subject>:" prefix, e.g. "Male:" in 85_02.c3d).
inline constexpr std::array<std::string_view, 41> kCmu41MarkerLabels = {
    "LFWT", "RFWT", "LBWT", "RBWT", "LTHI", "LKNE", "LSHN", "LANK", "LHEE", "LMT5", "LTOE",
    "RTHI", "RKNE", "RSHN", "RANK", "RHEE", "RMT5", "RTOE", "CLAV", "STRN", "C7",   "T10",
    "RBAC", "LFHD", "RFHD", "LBHD", "RBHD", "LSHO", "LUPA", "LELB", "LFRM", "LWRA", "LWRB",
    "LFIN", "RSHO", "RUPA", "RELB", "RFRM", "RWRA", "RWRB", "RFIN"};

// The same 41 labels in the order of the HDM05 C3D files (after their
// "<subject>:" prefix, e.g. "Bastian:"; those files also hold three unlabelled
// points "*0".."*2" before them): head first, then trunk, arms, waist and
// legs. The HDM05 suit has the CMU labels, RBAC included.
inline constexpr std::array<std::string_view, 41> kHdm05MarkerLabels = {
    "LFHD", "RFHD", "LBHD", "RBHD", "C7",   "T10",  "CLAV", "STRN", "RBAC", "LSHO", "LUPA",
    "LELB", "LFRM", "LWRA", "LWRB", "LFIN", "RSHO", "RUPA", "RELB", "RFRM", "RWRA", "RWRB",
    "RFIN", "LFWT", "RFWT", "LBWT", "RBWT", "LTHI", "LKNE", "LSHN", "LANK", "LHEE", "LTOE",
    "LMT5", "RTHI", "RKNE", "RSHN", "RANK", "RHEE", "RTOE", "RMT5"};

// The 39 labels of Vicon's Plug-in Gait full-body marker set, in the order
// Plug-in Gait lists them: head, trunk (RBAK on the right scapula only),
// left and right arm, pelvis, left and right leg.
inline constexpr std::array<std::string_view, 39> kGenericMarkerLabels = {
    "LFHD", "RFHD", "LBHD", "RBHD", "C7",   "T10",  "CLAV", "STRN", "RBAK", "LSHO", "LUPA", "LELB", "LFRM",
    "LWRA", "LWRB", "LFIN", "RSHO", "RUPA", "RELB", "RFRM", "RWRA", "RWRB", "RFIN", "LASI", "RASI", "LPSI",
    "RPSI", "LTHI", "LKNE", "LTIB", "LANK", "LHEE", "LTOE", "RTHI", "RKNE", "RTIB", "RANK", "RHEE", "RTOE"};

// The CMU-like template with the 41-marker set ("cmu41"), markers in
// kCmu41MarkerLabels order. Markers sit on the skin (on their capsule's
// surface, their centre one marker radius out) at the landmarks their labels
// name; the wrist-bar markers (WRA, WRB) stand 27 mm further out, at the ends
// of the bar. The thigh, shank and upper-arm and forearm markers sit at
// different heights left and right, and RBAC is on the right only, as on a
// real suit. Throws Error when options fail Check.
BodyTemplate MakeCmu41Template(const BodyTemplateOptions& options = {});

// "hdm05": the cmu41 skeleton and capsules with the HDM05 suit, markers in
// kHdm05MarkerLabels order, at the marker centres measured on an HDM05
// subject standing in the T-pose (HDM_bd_05-01_01_120.c3d), the head
// markers CMU's: symmetric thigh, shank, upper-arm and forearm markers, the
// knee markers lower, ankle and heel markers higher, MT5 further out, CLAV
// lower, T10 higher, the elbow and wrist markers nearer the shoulder than
// CMU's (docs/templates.md).
BodyTemplate MakeHdm05Template(const BodyTemplateOptions& options = {});

// "generic": the cmu41 skeleton and capsules with Plug-in Gait's full-body
// set, markers in kGenericMarkerLabels order, on the skin at the landmarks
// Plug-in Gait's guide names. Where that landmark is a CMU one the marker
// sits where cmu41 has it: ASI and PSI are CMU's FWT and BWT (the iliac
// spines), RBAK is RBAC, and KNE, ANK, FHD, SHO, ELB, WRA, WRB, FIN, C7,
// T10, CLAV and STRN are the same. Elsewhere: THI and TIB on the lateral
// line hip–knee and knee–ankle, in the lower third on the left and 12 and
// 10 cm higher on the right; UPA in the upper third on the left and the
// lower third on the right, FRM in the lower third on the left and the
// upper third on the right (as Plug-in Gait has them, for the labeller's
// sake); TOE over the second metatarsal head on the foot ("LeftFoot"),
// just behind the toe joint; HEE on the back of the heel within 1 cm of
// TOE's height; BHD level with FHD (docs/templates.md).
BodyTemplate MakeGenericTemplate(const BodyTemplateOptions& options = {});

}  // namespace opticap::core
