// The session's samples, kept on disk as they are taken so that nothing is lost.
//
// Every change (a sample added or removed, a reset, a load) rewrites the session's samples file
// (format handeye_ata/samples-1) with writeFileAtomically, so a crash at any moment leaves either the
// previous or the new valid file. A file that would be overwritten while it holds samples of another
// session (a new session without resume, a corrupt or mismatched file, a reset) is first renamed to a
// backup beside it, and the name is reported.
//
// A write that fails (a full disk) changes nothing on disk: the samples stay in memory, stored() keeps counting
// only what the file holds, writeError() says why, and retry() (or the next change) writes them all.
#pragma once

#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <vector>

#include "handeye_ata/core/types.h"

namespace handeye_ata {

class SampleStore {
 public:
  /// `header` gives the setup and frames every sample of the session must share; `path` is the session
  /// file (empty: the samples are kept in memory only, as handeye_from_bag does until it writes its output).
  SampleStore(const SampleSet& header, const std::string& path);

  /// Starts the session. resume = true: loads the session file when it exists (it must be valid and match
  /// the setup and frames); otherwise an existing file with samples is moved to a backup. Returns a
  /// one-line account of what happened. Never throws for a bad file: it is moved aside and reported.
  std::string open(bool resume);

  /// Appends a sample and rewrites the file. When writing fails the sample stays in memory (the next
  /// write retries) and HandEyeError names the problem.
  void add(const Sample& sample);
  /// The same for a sample whose corner_ids name points of `points` (another table, e.g. the pairing's): they are
  /// renumbered into the session's target_points (addSampleWithCorners).
  void add(const Sample& sample, const std::vector<Eigen::Vector3d>& points);
  /// Writes the samples again when the file is behind memory; true when the file is up to date.
  bool retry();
  /// Removes sample `index`; HandEyeError when out of range.
  void remove(int index);
  /// Clears the samples; the previous file is kept as a backup. Returns the backup's name ("" if none).
  std::string reset();
  /// Replaces the samples by those of `path` (empty: the session file). A corrupt file or one whose setup
  /// or frames differ throws HandEyeError and changes nothing. Returns the backup's name ("" if none).
  std::string load(const std::string& path);
  /// load() of a set read already (`source` names it in errors), so that a caller can read the file without
  /// holding the lock that guards the store.
  std::string replace(const SampleSet& loaded, const std::string& source);
  /// Writes the samples to `path` (empty: the session file).
  void save(const std::string& path) const;
  /// Sets the stereo extrinsic (right camera in the left frame) written into the file's stereo block.
  void setStereoExtrinsic(const Eigen::Isometry3d& left_T_right);
  /// Sets the camera model of the left (right = false) or right camera's corners (the file's camera_info or
  /// camera_info_right).
  void setCameraInfo(const CameraModel& model, bool right);

  const SampleSet& set() const { return set_; }
  const std::vector<Sample>& samples() const { return set_.samples; }
  const std::string& path() const { return path_; }
  /// Samples the session file holds (all of them when the file is up to date, or without a file).
  size_t stored() const { return path_.empty() ? set_.samples.size() : stored_; }
  /// Whether memory holds changes the file does not (the last write failed), and why.
  bool behind() const { return !write_error_.empty(); }
  const std::string& writeError() const { return write_error_; }

  /// Why `other` cannot join this session (setup or a frame differs), or nullopt when it can.
  std::optional<std::string> mismatch(const SampleSet& other) const;

 private:
  void write();
  std::string backup(const std::string& why) const;

  SampleSet set_;
  std::string path_;
  size_t stored_ = 0;        // samples in the file as last written or read
  std::string write_error_;  // why the last write failed; empty when the file is up to date
};

/// Renames `path` to `path.<why>-YYYYmmdd-HHMMSS[-N]` (a name not yet taken) and returns the new name.
std::string moveAside(const std::string& path, const std::string& why);

/// Expands a leading "~/" with $HOME; `default_name` under $ROS_HOME/handeye_ata (default ~/.ros) when empty.
std::string sessionPath(const std::string& path, const std::string& default_name);

}  // namespace handeye_ata
