// The tools that run Ceres keep its logging (glog) quiet: a tool that succeeds prints its result and nothing
// else; --verbose lets the libraries speak.
#pragma once

#include <glog/logging.h>

namespace handeye_ata {
namespace tools {

/// Before any Ceres call: glog to stderr (never to files in /tmp), and only fatal messages unless `verbose`.
inline void quietLibraryLogging(const char* argv0, bool verbose) {
  FLAGS_logtostderr = true;
  FLAGS_minloglevel = verbose ? google::GLOG_INFO : google::GLOG_FATAL;
  if (!google::IsGoogleLoggingInitialized()) google::InitGoogleLogging(argv0);
}

}  // namespace tools
}  // namespace handeye_ata
