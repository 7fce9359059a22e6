#include "handeye_ata/io/sample_store.h"

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>

#include "handeye_ata/core/error.h"
#include "handeye_ata/io/yaml_io.h"

namespace handeye_ata {

namespace fs = std::filesystem;

std::string moveAside(const std::string& path, const std::string& why) {
  char stamp[32];
  const std::time_t now = std::time(nullptr);
  std::strftime(stamp, sizeof(stamp), "%Y%m%d-%H%M%S", std::localtime(&now));
  const std::string base = path + "." + why + "-" + stamp;
  std::string candidate = base;
  std::error_code ec;
  for (int n = 1; fs::exists(candidate, ec); ++n) candidate = base + "-" + std::to_string(n);
  if (std::rename(path.c_str(), candidate.c_str()) != 0) {
    throw HandEyeError(path + ": cannot move aside to " + candidate + " (" + std::strerror(errno) + ")");
  }
  return candidate;
}

std::string sessionPath(const std::string& path, const std::string& default_name) {
  const char* home = std::getenv("HOME");
  const std::string home_dir = home ? home : ".";
  if (path.empty()) {
    const char* ros_home = std::getenv("ROS_HOME");
    const std::string dir = ros_home && *ros_home ? std::string(ros_home) : home_dir + "/.ros";
    return dir + "/handeye_ata/" + default_name;
  }
  if (path == "~" || path.rfind("~/", 0) == 0) return home_dir + path.substr(1);
  return path;
}

SampleStore::SampleStore(const SampleSet& header, const std::string& path) : set_(header), path_(path) {
  set_.samples.clear();
}

std::optional<std::string> SampleStore::mismatch(const SampleSet& other) const {
  if (other.setup != set_.setup) {
    return "setup is " + toString(other.setup) + ", this session is " + toString(set_.setup);
  }
  const auto differ = [](const std::string& key, const std::string& theirs, const std::string& ours) {
    return key + " is '" + theirs + "', this session uses '" + ours + "'";
  };
  const Frames &a = other.frames, &b = set_.frames;
  if (a.robot_base != b.robot_base) return differ("frames.robot_base", a.robot_base, b.robot_base);
  if (a.robot_effector != b.robot_effector) return differ("frames.robot_effector", a.robot_effector, b.robot_effector);
  if (a.camera != b.camera) return differ("frames.camera", a.camera, b.camera);
  if (a.target != b.target) return differ("frames.target", a.target, b.target);
  if (!a.camera_right.empty() && !b.camera_right.empty() && a.camera_right != b.camera_right) {
    return differ("frames.camera_right", a.camera_right, b.camera_right);
  }
  return std::nullopt;
}

void SampleStore::write() {
  if (path_.empty()) return;
  try {
    saveSamples(path_, set_);
  } catch (const HandEyeError& e) {
    write_error_ = e.what();
    throw;
  }
  stored_ = set_.samples.size();
  write_error_.clear();
}

bool SampleStore::retry() {
  if (!behind()) return true;
  try {
    write();
  } catch (const HandEyeError&) {
    return false;
  }
  return true;
}

std::string SampleStore::backup(const std::string& why) const {
  std::error_code ec;
  if (path_.empty() || !fs::exists(path_, ec)) return "";
  return moveAside(path_, why);
}

std::string SampleStore::open(bool resume) {
  if (path_.empty()) return "samples kept in memory only";
  std::string account;
  std::error_code ec;
  const bool exists = fs::exists(path_, ec);
  if (ec) throw HandEyeError(path_ + ": cannot check the samples file (" + ec.message() + ")");
  if (exists) {
    std::optional<SampleSet> existing;
    std::string problem;
    try {
      existing = loadSamples(path_);
      if (const auto why = mismatch(*existing)) problem = path_ + ": " + *why;
    } catch (const HandEyeError& e) {
      problem = e.what();
    }
    if (resume && problem.empty()) {
      set_.samples = existing->samples;
      stored_ = set_.samples.size();
      if (existing->left_T_right) set_.left_T_right = existing->left_T_right;
      return "resumed " + std::to_string(set_.samples.size()) + " samples from " + path_;
    }
    if (!problem.empty()) {
      const std::string moved = moveAside(path_, resume ? "unusable" : "previous");
      account = (resume ? "cannot resume: " : "") + problem + "; the file is kept as " + moved + "; ";
    } else if (!existing->samples.empty()) {
      account = "previous session's " + std::to_string(existing->samples.size()) + " samples kept as " +
                moveAside(path_, "previous") + " (resume:=true continues a session); ";
    }
  } else if (resume) {
    account = "nothing to resume (" + path_ + " does not exist); ";
  }
  write();
  return account + "new session in " + path_;
}

void SampleStore::add(const Sample& sample) {
  set_.samples.push_back(sample);
  write();
}

void SampleStore::add(const Sample& sample, const std::vector<Eigen::Vector3d>& points) {
  addSampleWithCorners(&set_, sample, points);
  write();
}

void SampleStore::remove(int index) {
  if (index < 0 || index >= static_cast<int>(set_.samples.size())) {
    throw HandEyeError("no sample " + std::to_string(index) + " (the session has " +
                       std::to_string(set_.samples.size()) + ", indices from 0)");
  }
  set_.samples.erase(set_.samples.begin() + index);
  write();
}

std::string SampleStore::reset() {
  std::string moved;
  if (!set_.samples.empty()) moved = backup("reset");
  set_.samples.clear();
  write();
  return moved;
}

std::string SampleStore::load(const std::string& path) {
  const std::string source = path.empty() ? path_ : path;
  if (source.empty()) throw HandEyeError("no samples file given");
  return replace(loadSamples(source), source);  // throws on a corrupt file; nothing changed yet
}

std::string SampleStore::replace(const SampleSet& loaded, const std::string& source) {
  if (const auto why = mismatch(loaded)) {
    throw HandEyeError(source + ": " + *why + "; the current samples are kept");
  }
  std::string moved;
  std::error_code ec;
  if (!set_.samples.empty() && fs::absolute(source, ec) != fs::absolute(path_, ec)) moved = backup("before-load");
  set_.samples = loaded.samples;
  if (loaded.left_T_right) set_.left_T_right = loaded.left_T_right;
  write();
  return moved;
}

void SampleStore::save(const std::string& path) const {
  const std::string target = path.empty() ? path_ : path;
  if (target.empty()) throw HandEyeError("no samples file given");
  saveSamples(target, set_);
}

void SampleStore::setStereoExtrinsic(const Eigen::Isometry3d& left_T_right) {
  set_.left_T_right = left_T_right;
  write();
}

void SampleStore::setCameraInfo(const CameraModel& model, bool right) {
  (right ? set_.camera_info_right : set_.camera_info) = model;
  write();
}

}  // namespace handeye_ata
