#include "opticap/synthetic/procedural_motion.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <string>

#include "gait_motion.h"
#include "jump_motion.h"
#include "opticap/core/error.h"
#include "range_of_motion.h"

namespace opticap::synthetic {
namespace {

constexpr std::array<std::string_view, 5> kKindNames = {"tpose", "rom", "walk", "jog", "jump"};

std::string Number(double value) {
  char text[32];
  std::snprintf(text, sizeof(text), "%g", value);
  return text;
}

}  // namespace

std::string_view ToString(MotionKind kind) { return kKindNames[static_cast<int>(kind)]; }

std::optional<MotionKind> ParseMotionKind(std::string_view name) {
  std::string lower(name);
  for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  for (std::size_t i = 0; i < kKindNames.size(); ++i) {
    if (kKindNames[i] == lower) return static_cast<MotionKind>(i);
  }
  return std::nullopt;
}

void ProceduralMotionOptions::Check() const {
  if (frame_count < 1) throw core::Error("procedural motion: frame_count must be at least 1");
  if (!(rate_hz > 0.0 && rate_hz <= 10000.0)) {
    throw core::Error("procedural motion: rate_hz must be in (0, 10000], not " + Number(rate_hz));
  }
  if (!(path_radius_m >= 0.5 && path_radius_m <= 10.0)) {
    throw core::Error("procedural motion: path_radius_m must be between 0.5 and 10 m, not " + Number(path_radius_m));
  }
  if (speed_m_per_s) {
    const double speed = *speed_m_per_s;
    if (!std::isfinite(speed) || speed <= 0.0) {
      throw core::Error("procedural motion: speed_m_per_s must be a positive number, not " + Number(speed));
    }
    if (kind == MotionKind::kWalk && !(speed >= 0.5 && speed <= 1.8)) {
      throw core::Error("procedural motion: a walk's speed must be between 0.5 and 1.8 m/s, not " + Number(speed));
    }
    if (kind == MotionKind::kJog && !(speed >= 1.6 && speed <= 3.5)) {
      throw core::Error("procedural motion: a jog's speed must be between 1.6 and 3.5 m/s, not " + Number(speed));
    }
  }
  const double speed = ProceduralSpeed(*this);
  if (speed * speed / path_radius_m > kMaxTurnAccelerationMPerS2) {
    throw core::Error("procedural motion: " + Number(speed) + " m/s on a circle of " + Number(path_radius_m) +
                      " m turns too tightly (v²/r above " + Number(kMaxTurnAccelerationMPerS2) +
                      " m/s²); use a larger path_radius_m or a lower speed");
  }
}

double ProceduralSpeed(const ProceduralMotionOptions& options) {
  switch (options.kind) {
    case MotionKind::kWalk: return options.speed_m_per_s.value_or(kDefaultWalkSpeedMPerS);
    case MotionKind::kJog: return options.speed_m_per_s.value_or(kDefaultJogSpeedMPerS);
    default: return 0.0;
  }
}

core::Pose ProceduralPoseAt(const Subject& subject, const ProceduralMotionOptions& options, double time_s) {
  options.Check();
  switch (options.kind) {
    case MotionKind::kTPose: return core::Pose::Reference(subject.skeleton);
    case MotionKind::kRangeOfMotion:
      // The last frame ends the sequence.
      return RangeOfMotionPoseAt(subject, std::max(options.frame_count - 1, 1) / options.rate_hz, time_s);
    case MotionKind::kWalk:
    case MotionKind::kJog:
      return GaitPoseAt(subject,
                        {options.kind == MotionKind::kWalk ? Gait::kWalk : Gait::kJog, ProceduralSpeed(options),
                         options.path_radius_m},
                        time_s);
    case MotionKind::kJump: return JumpPoseAt(subject, time_s);
  }
  throw core::Error("procedural motion: unknown kind");
}

core::Motion MakeProceduralMotion(const Subject& subject, const ProceduralMotionOptions& options) {
  options.Check();
  core::Motion motion;
  motion.rate_hz = options.rate_hz;
  motion.frames.reserve(options.frame_count);
  for (int frame = 0; frame < options.frame_count; ++frame) {
    motion.frames.push_back(ProceduralPoseAt(subject, options, frame / options.rate_hz));
  }
  return motion;
}

}  // namespace opticap::synthetic
