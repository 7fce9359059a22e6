#include "handeye_ata/io/image_poses.h"

#include <filesystem>

#include "handeye_ata/core/error.h"
#include "handeye_ata/core/yaml_util.h"

namespace handeye_ata {

ImagePoses loadImagePoses(const std::string& path) {
  const YAML::Node root = loadYamlMapping(readTextFile(path), path);
  const std::filesystem::path folder = std::filesystem::path(path).parent_path();
  try {
    ImagePoses out;
    try {
      out.setup = parseSetup(yamlText(yamlRequired(root, "setup", ""), "setup"));
    } catch (const YamlFieldError&) {
      throw;
    } catch (const HandEyeError& e) {
      failField("setup", e.what());
    }
    if (const YAML::Node frames = root["frames"]) {
      if (!frames.IsMap()) failField("frames", "expected a mapping");
      const auto read = [&](const char* key, std::string* value) {
        if (frames[key]) *value = yamlText(frames[key], std::string("frames.") + key);
      };
      read("robot_base", &out.frames.robot_base);
      read("robot_effector", &out.frames.robot_effector);
      read("camera", &out.frames.camera);
      read("camera_right", &out.frames.camera_right);
      read("target", &out.frames.target);
    }
    const YAML::Node samples = yamlRequired(root, "samples", "");
    if (!samples.IsSequence()) failField("samples", "expected a list of {image, robot}");
    for (size_t i = 0; i < samples.size(); ++i) {
      const std::string field = "samples[" + std::to_string(i) + "]";
      if (!samples[i].IsMap()) failField(field, "expected a mapping {image, robot}");
      ImagePose entry;
      const auto resolve = [&](const std::filesystem::path& image) {
        return (image.is_absolute() || folder.empty() ? image : folder / image).string();
      };
      entry.image = resolve(yamlText(yamlRequired(samples[i], "image", field), field + ".image"));
      if (samples[i]["image_right"])
        entry.image_right = resolve(yamlText(samples[i]["image_right"], field + ".image_right"));
      if (i > 0 && entry.image_right.empty() != out.images.front().image_right.empty()) {
        failField(field + ".image_right", entry.image_right.empty()
                                              ? "missing (samples[0] has one: every entry or none)"
                                              : "given, but samples[0] has none (every entry or none)");
      }
      entry.base_T_effector = parsePose(yamlRequired(samples[i], "robot", field), field + ".robot");
      out.images.push_back(entry);
    }
    return out;
  } catch (const YamlFieldError& e) {
    throw HandEyeError(path + ": " + e.what());
  }
}

}  // namespace handeye_ata
