#include "handeye_ata/core/yaml_util.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/parser.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <map>
#include <sstream>
#include <utility>
#include <vector>

#include "handeye_ata/core/error.h"
#include "handeye_ata/core/se3.h"
#include "handeye_ata/core/text.h"

namespace handeye_ata {

namespace {

std::string fileKind(mode_t mode) {
  if (S_ISDIR(mode)) return "a directory";
  if (S_ISFIFO(mode)) return "a named pipe";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISSOCK(mode)) return "a socket";
  return "not a regular file";
}

std::string mebibytes(size_t bytes) {
  std::ostringstream s;
  s.precision(3);
  s << static_cast<double>(bytes) / double(1 << 20) << " MiB";
  return s.str();
}

std::string tooLarge(const std::string& path, const std::string& size, size_t max_bytes) {
  return path + ": too large (" + size + "; at most " + mebibytes(max_bytes) + " for this kind of file)";
}

// Refuses what is not a regular file of at most max_bytes.
void checkStat(const std::string& path, const struct stat& st, size_t max_bytes) {
  if (!S_ISREG(st.st_mode)) throw HandEyeError(path + ": not a regular file (" + fileKind(st.st_mode) + ")");
  if (static_cast<unsigned long long>(st.st_size) > max_bytes) {
    throw HandEyeError(tooLarge(path, mebibytes(static_cast<size_t>(st.st_size)), max_bytes));
  }
}

// open(2) that never blocks on a named pipe (O_NONBLOCK; regular files ignore it), and its fstat checked.
int openChecked(const std::string& path, size_t max_bytes, struct stat* st) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) throw HandEyeError(path + ": cannot open (" + std::strerror(errno) + ")");
  if (::fstat(fd, st) != 0) {
    const std::string err = std::strerror(errno);
    ::close(fd);
    throw HandEyeError(path + ": cannot read (" + err + ")");
  }
  try {
    checkStat(path, *st, max_bytes);
  } catch (...) {
    ::close(fd);
    throw;
  }
  return fd;
}

// Finds duplicate and non-text keys in yaml-cpp's event stream, which neither expands aliases nor builds nodes.
// The first problem is kept, not thrown: a syntax error further on (whose events can look like odd keys) is
// what the document's reader must hear about first.
class KeyChecker : public YAML::EventHandler {
 public:
  explicit KeyChecker(std::string source) : source_(std::move(source)) {}
  const std::string& problem() const { return problem_; }

  void OnDocumentStart(const YAML::Mark&) override {}
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& mark, YAML::anchor_t) override { node(mark, Kind::Null, ""); }
  void OnAlias(const YAML::Mark& mark, YAML::anchor_t) override { node(mark, Kind::Alias, ""); }
  void OnScalar(const YAML::Mark& mark, const std::string&, YAML::anchor_t, const std::string& value) override {
    node(mark, Kind::Scalar, value);
  }
  void OnSequenceStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {
    node(mark, Kind::Sequence, "");
    frames_.push_back(Frame{false, true, {}});
  }
  void OnSequenceEnd() override { frames_.pop_back(); }
  void OnMapStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {
    node(mark, Kind::Map, "");
    frames_.push_back(Frame{true, true, {}});
  }
  void OnMapEnd() override { frames_.pop_back(); }

 private:
  enum class Kind { Null, Alias, Scalar, Sequence, Map };
  struct Frame {
    bool is_map;
    bool expecting_key;
    std::map<std::string, int> keys;  // key -> its line
  };

  // Every node event: a key when the enclosing mapping expects one, else a value.
  void node(const YAML::Mark& mark, Kind kind, const std::string& value) {
    if (frames_.empty() || !frames_.back().is_map) return;
    Frame& f = frames_.back();
    const bool is_key = f.expecting_key;
    f.expecting_key = !f.expecting_key;
    if (!is_key || !problem_.empty()) return;
    const std::string where = source_ + ": line " + std::to_string(mark.line + 1) + ": ";
    if (kind != Kind::Scalar) {
      static const char* const kNames[] = {"null", "an alias", "", "a list", "a mapping"};
      problem_ = where + "a key must be plain text, not " + kNames[static_cast<int>(kind)];
      return;
    }
    const auto [it, inserted] = f.keys.emplace(value, mark.line + 1);
    if (!inserted) {
      problem_ = where + "duplicate key '" + value + "' (first on line " + std::to_string(it->second) +
                 "; a key may appear once in a mapping)";
    }
  }

  std::string source_;
  std::string problem_;
  std::vector<Frame> frames_;
};

}  // namespace

size_t checkInputFile(const std::string& path, size_t max_bytes) {
  struct stat st {};
  ::close(openChecked(path, max_bytes, &st));
  return static_cast<size_t>(st.st_size);
}

std::string readTextFile(const std::string& path, size_t max_bytes) {
  struct stat st {};
  const int fd = openChecked(path, max_bytes, &st);
  // Read to the end, but never past the limit: a file that grows while it is read is caught too.
  std::string text(static_cast<size_t>(st.st_size) + 1, '\0');
  size_t done = 0;
  std::string error;
  for (;;) {
    if (done == text.size()) {
      if (text.size() > max_bytes) {
        error = tooLarge(path, "it grew while being read", max_bytes);
        break;
      }
      text.resize(std::min(max_bytes + 1, 2 * text.size()));
    }
    const ssize_t r = ::read(fd, &text[done], text.size() - done);
    if (r < 0 && errno == EINTR) continue;
    if (r < 0) {
      error = path + ": cannot read (" + std::strerror(errno) + ")";
      break;
    }
    if (r == 0) break;
    done += static_cast<size_t>(r);
  }
  ::close(fd);
  if (!error.empty()) throw HandEyeError(error);
  text.resize(done);
  return text;
}

YAML::Node loadYaml(const std::string& text, const std::string& source) {
  try {
    std::istringstream in(text);
    YAML::Parser parser(in);
    KeyChecker checker(source);
    const bool any = parser.HandleNextDocument(checker);
    if (!checker.problem().empty()) throw HandEyeError(checker.problem());
    if (any && parser.HandleNextDocument(checker)) {
      throw HandEyeError(source + ": more than one YAML document (a file holds one)");
    }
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

int yamlCount(const YAML::Node& node, const std::string& field, int max) {
  const double v = yamlDouble(node, field);
  if (v != std::floor(v) || v < 0.0 || v > max) {
    failField(field, "expected a whole number from 0 to " + std::to_string(max));
  }
  return static_cast<int>(v);
}

void yamlEmitVector(YAML::Emitter& out, const double* v, int n) {
  out << YAML::Flow << YAML::BeginSeq;
  for (int k = 0; k < n; ++k) out << v[k];
  out << YAML::EndSeq;
}

Eigen::Isometry3d parsePose(const YAML::Node& node, const std::string& field) {
  if (!node.IsMap()) failField(field, "expected {translation: [x, y, z], rotation: [qx, qy, qz, qw]}");
  const Eigen::Vector3d t = yamlVector<3>(yamlRequired(node, "translation", field), field + ".translation");
  if (t.stableNorm() > kMaxTranslationM) {  // stableNorm: the norm of [1e308, 0, 0] is 1e308, not inf
    std::ostringstream s;
    s << "translation of " << t.stableNorm() << " m is beyond the " << kMaxTranslationM << " m a pose may have"
      << unitsHint(t.stableNorm());
    failField(field + ".translation", s.str());
  }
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

std::string cameraCalibrationYaml(const CameraCalibrationFields& c) {
  YAML::Emitter out;
  out.SetDoublePrecision(12);
  const auto matrix = [&](const char* key, int rows, int cols, const double* row_major) {
    out << YAML::Key << key << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "rows" << YAML::Value << rows << YAML::Key << "cols" << YAML::Value << cols;
    out << YAML::Key << "data" << YAML::Value << YAML::Flow << YAML::BeginSeq;
    for (int k = 0; k < rows * cols; ++k) out << row_major[k];
    out << YAML::EndSeq << YAML::EndMap;
  };
  const Eigen::Matrix<double, 3, 3, Eigen::RowMajor> K = c.K, R = c.R;
  out << YAML::BeginMap;
  out << YAML::Key << "image_width" << YAML::Value << c.image_width;
  out << YAML::Key << "image_height" << YAML::Value << c.image_height;
  out << YAML::Key << "camera_name" << YAML::Value << (c.camera_name.empty() ? "camera" : c.camera_name);
  matrix("camera_matrix", 3, 3, K.data());
  out << YAML::Key << "distortion_model" << YAML::Value << c.distortion_model;
  matrix("distortion_coefficients", 1, static_cast<int>(c.D.size()), c.D.data());
  matrix("rectification_matrix", 3, 3, R.data());
  if (c.P) {
    const Eigen::Matrix<double, 3, 4, Eigen::RowMajor> P = *c.P;
    matrix("projection_matrix", 3, 4, P.data());
  }
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

void writeFileAtomically(const std::string& path, const std::string& content) {
  namespace fs = std::filesystem;
  const fs::path target(path);
  std::error_code ec;
  if (target.has_parent_path()) fs::create_directories(target.parent_path(), ec);
  // One name per call, so that two threads writing the same file never share a temporary file.
  static std::atomic<unsigned> calls{0};
  const std::string tmp = path + ".tmp." + std::to_string(::getpid()) + "." + std::to_string(calls++);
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
