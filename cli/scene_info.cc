// `opticap info` for a scene file (.toml with the tables of a synthetic
// scene; `opticap synth --scene FILE` renders it).

#include <cstdio>
#include <iostream>
#include <string>

#include <nlohmann/json.hpp>

#include "info_command.h"
#include "opticap/synthetic/scene_file.h"

namespace opticap::cli {

void PrintSceneInfo(const std::filesystem::path& path, bool json) {
  const synthetic::Scene scene = synthetic::ReadSceneFile(path);
  const bool subject = scene.kind == synthetic::SceneKind::kSubject;
  const std::string kind = subject ? "subject" : "calibration";
  const std::string motion = scene.motion.source == synthetic::MotionSource::kProcedural
                                 ? std::string(synthetic::ToString(scene.motion.procedural.kind))
                                 : std::string(synthetic::ToString(scene.motion.source)) + " " +
                                       scene.motion.file.string();
  const std::string cameras = scene.rig_file.empty() ? std::to_string(scene.rig.camera_count) + " (generated)"
                                                     : "from " + scene.rig_file.string();

  if (json) {
    nlohmann::ordered_json out;
    out["file"] = path.string();
    out["format"] = "scene";
    out["name"] = scene.name;
    out["kind"] = kind;
    out["seed"] = scene.seed;
    if (subject) out["motion"] = motion;
    out["cameras"] = cameras;
    std::cout << out.dump(2) << "\n";
    return;
  }

  std::printf("file:             %s\n", path.string().c_str());
  std::printf("format:           synthetic scene (TOML; opticap synth --scene FILE renders it)\n");
  std::printf("name:             %s\n", scene.name.c_str());
  std::printf("kind:             %s\n", kind.c_str());
  std::printf("seed:             %llu\n", static_cast<unsigned long long>(scene.seed));
  if (subject) std::printf("motion:           %s\n", motion.c_str());
  std::printf("cameras:          %s\n", cameras.c_str());
}

}  // namespace opticap::cli
