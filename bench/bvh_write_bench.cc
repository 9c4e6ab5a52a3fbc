// BVH write of a 10,000-frame motion on a 31-joint skeleton (the size of a
// CMU take), beside a naive writer in the same run: the same Euler angles
// printed through iostreams with 17 significant digits.

#include <cmath>
#include <iomanip>
#include <numbers>
#include <sstream>

#include "baseline_ratio.h"
#include "opticap/core/euler.h"
#include "opticap/core/motion.h"
#include "opticap/core/skeleton.h"
#include "opticap/io/bvh_writer.h"

namespace {

using opticap::core::Joint;
using opticap::core::JointType;

constexpr int kFrames = 10000;
constexpr int kJoints = 31;

opticap::core::Skeleton MakeSkeleton() {
  std::vector<Joint> joints;
  for (int i = 0; i < kJoints; ++i) {
    Joint joint;
    joint.name = "joint" + std::to_string(i);
    joint.parent = i == 0 ? -1 : (i - 1) / 2;  // a balanced tree, parents first
    joint.offset_in_parent = i == 0 ? Eigen::Vector3d(0, 0, 1) : Eigen::Vector3d(0.05 * (i % 3), 0.02, -0.2);
    joint.type = i == 0 ? JointType::kFreeRoot : JointType::kBall;
    joints.push_back(joint);
  }
  return opticap::core::Skeleton(std::move(joints));
}

opticap::core::Motion MakeMotion(const opticap::core::Skeleton& skeleton) {
  opticap::core::Motion motion;
  motion.rate_hz = 120.0;
  motion.frames.reserve(kFrames);
  for (int frame = 0; frame < kFrames; ++frame) {
    opticap::core::Pose pose = opticap::core::Pose::Reference(skeleton);
    const double t = frame / motion.rate_hz;
    pose.local_translations[0] = {std::sin(0.5 * t), 0.3 * t, 1.0 + 0.02 * std::sin(6 * t)};
    for (int i = 0; i < kJoints; ++i) {
      const Eigen::Vector3d angles(0.6 * std::sin(1.3 * t + i), 0.4 * std::sin(2.1 * t + 0.5 * i), 0.8 * std::cos(0.7 * t + i));
      pose.local_rotations[i] = opticap::core::QuaternionFromEuler(opticap::core::EulerOrder::kZXY, angles);
    }
    motion.frames.push_back(std::move(pose));
  }
  return motion;
}

const opticap::core::Skeleton& BenchSkeleton() {
  static const opticap::core::Skeleton skeleton = MakeSkeleton();
  return skeleton;
}

const opticap::core::Motion& BenchMotion() {
  static const opticap::core::Motion motion = MakeMotion(BenchSkeleton());
  return motion;
}

// Baseline: the MOTION section only (the hierarchy is negligible), the same
// numbers and conversions, formatted by iostreams.
void NaiveWriteMotion(std::ostream& out, const opticap::core::Skeleton& skeleton, const opticap::core::Motion& motion) {
  out << std::setprecision(17);
  out << "MOTION\nFrames: " << motion.FrameCount() << "\nFrame Time: " << 1.0 / motion.rate_hz << "\n";
  constexpr double kDegrees = 180.0 / std::numbers::pi;
  for (const opticap::core::Pose& pose : motion.frames) {
    const Eigen::Vector3d root = pose.local_translations[0] * 100.0;
    out << root.x() << ' ' << root.z() << ' ' << -root.y();
    for (int i = 0; i < skeleton.JointCount(); ++i) {
      const Eigen::Vector3d angles = opticap::core::EulerFromQuaternion(opticap::core::EulerOrder::kZXY, pose.local_rotations[i]);
      out << ' ' << angles[0] * kDegrees << ' ' << angles[1] * kDegrees << ' ' << angles[2] * kDegrees;
    }
    out << '\n';
  }
}

void BM_NaiveIostreamWrite(benchmark::State& state) {
  std::size_t bytes = 0;
  for (auto _ : state) {
    std::ostringstream out;
    NaiveWriteMotion(out, BenchSkeleton(), BenchMotion());
    bytes = out.str().size();
    benchmark::DoNotOptimize(bytes);
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * bytes));
  state.counters["frames/s"] = benchmark::Counter(static_cast<double>(state.iterations()) * kFrames, benchmark::Counter::kIsRate);
}

void BM_WriteBvh(benchmark::State& state) {
  std::size_t bytes = 0;
  for (auto _ : state) {
    std::ostringstream out;
    opticap::io::WriteBvh(out, BenchSkeleton(), BenchMotion());
    bytes = out.str().size();
    benchmark::DoNotOptimize(bytes);
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * bytes));
  state.counters["frames/s"] = benchmark::Counter(static_cast<double>(state.iterations()) * kFrames, benchmark::Counter::kIsRate);
}

BENCHMARK(BM_NaiveIostreamWrite)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_WriteBvh)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  BenchMotion();  // built before timing
  opticap::bench::BaselineRatioReporter reporter;
  reporter.AddRatio("BM_WriteBvh", "BM_NaiveIostreamWrite");
  return opticap::bench::RunWithRatios(argc, argv, reporter);
}
