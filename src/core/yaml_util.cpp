#include "handeye_ata/core/yaml_util.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "handeye_ata/core/error.h"
#include "handeye_ata/core/se3.h"

namespace handeye_ata {

std::string readTextFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw HandEyeError(path + ": cannot open (" + std::strerror(errno) + ")");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

YAML::Node loadYaml(const std::string& text, const std::string& source) {
  try {
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw HandEyeError(source + ": invalid YAML: " + e.what());
  }
}

YAML::Node loadYamlMapping(const std::string& text, const std::string& source) {
  YAML::Node root = loadYaml(text, source);
  if (!root.IsMap()) throw HandEyeError(source + ": not a YAML mapping");
  return root;
}

double yamlNumber(const YAML::Node& node, const std::string& key, Sign sign) {
  double v;
  try {
    v = node.as<double>();
  } catch (const YAML::Exception&) {
    failField(key, "expected a number");
  }
  const bool positive = sign == Sign::Positive;
  if (!std::isfinite(v) || v < 0.0 || (positive && v == 0.0)) {
    failField(key, std::string("must be ") + (positive ? "positive" : "non-negative"));
  }
  return v;
}

std::string yamlText(const YAML::Node& node, const std::string& key) {
  if (!node.IsScalar()) failField(key, "expected a string");
  return node.as<std::string>();
}

bool yamlFlag(const YAML::Node& node, const std::string& key) {
  try {
    return node.as<bool>();
  } catch (const YAML::Exception&) {
    failField(key, "expected true or false");
  }
}

[[noreturn]] void failField(const std::string& field, const std::string& reason) {
  throw YamlFieldError(field + ": " + reason);
}

YAML::Node yamlRequired(const YAML::Node& node, const std::string& key, const std::string& field) {
  if (!node.IsMap()) failField(field, "expected a mapping");
  const YAML::Node child = node[key];
  if (!child) failField(field.empty() ? key : field + "." + key, "missing");
  return child;
}

double yamlDouble(const YAML::Node& node, const std::string& field) {
  try {
    const double v = node.as<double>();
    if (!std::isfinite(v)) failField(field, "not a finite number");
    return v;
  } catch (const YAML::Exception&) {
    failField(field, "expected a number");
  }
}

void yamlEmitVector(YAML::Emitter& out, const double* v, int n) {
  out << YAML::Flow << YAML::BeginSeq;
  for (int k = 0; k < n; ++k) out << v[k];
  out << YAML::EndSeq;
}

Eigen::Isometry3d parsePose(const YAML::Node& node, const std::string& field) {
  if (!node.IsMap()) failField(field, "expected {translation: [x, y, z], rotation: [qx, qy, qz, qw]}");
  const Eigen::Vector3d t = yamlVector<3>(yamlRequired(node, "translation", field), field + ".translation");
  const Eigen::Vector4d q = yamlVector<4>(yamlRequired(node, "rotation", field), field + ".rotation");
  const double norm = q.norm();
  if (std::abs(norm - 1.0) > kQuaternionNormTolerance) {
    std::ostringstream s;
    s << "quaternion [qx, qy, qz, qw] has norm " << norm << ", not 1 (tolerance " << kQuaternionNormTolerance << ")";
    failField(field + ".rotation", s.str());
  }
  return makePose(Eigen::Quaterniond(q(3), q(0), q(1), q(2)), t);
}

void emitPose(YAML::Emitter& out, const Eigen::Isometry3d& pose) {
  const Eigen::Quaterniond q = canonicalQuaternion(pose.linear());
  const double t[3] = {pose.translation().x(), pose.translation().y(), pose.translation().z()};
  const double r[4] = {q.x(), q.y(), q.z(), q.w()};
  out << YAML::Flow << YAML::BeginMap;
  out << YAML::Key << "translation" << YAML::Value;
  yamlEmitVector(out, t, 3);
  out << YAML::Key << "rotation" << YAML::Value;
  yamlEmitVector(out, r, 4);
  out << YAML::EndMap;
}

void writeFileAtomically(const std::string& path, const std::string& content) {
  namespace fs = std::filesystem;
  const fs::path target(path);
  std::error_code ec;
  if (target.has_parent_path()) fs::create_directories(target.parent_path(), ec);
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd < 0) throw HandEyeError(path + ": cannot write (" + std::strerror(errno) + ")");
  size_t done = 0;
  while (done < content.size()) {
    const ssize_t w = ::write(fd, content.data() + done, content.size() - done);
    if (w < 0) {
      if (errno == EINTR) continue;
      const std::string err = std::strerror(errno);
      ::close(fd);
      ::unlink(tmp.c_str());
      throw HandEyeError(path + ": write failed (" + err + ")");
    }
    done += static_cast<size_t>(w);
  }
  if (::fsync(fd) != 0 || ::close(fd) != 0) {
    const std::string err = std::strerror(errno);
    ::unlink(tmp.c_str());
    throw HandEyeError(path + ": flush failed (" + err + ")");
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string err = std::strerror(errno);
    ::unlink(tmp.c_str());
    throw HandEyeError(path + ": rename failed (" + err + ")");
  }
  // Make the rename itself durable.
  const std::string dir = target.has_parent_path() ? target.parent_path().string() : ".";
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY);
  if (dfd >= 0) {
    ::fsync(dfd);
    ::close(dfd);
  }
}

}  // namespace handeye_ata
