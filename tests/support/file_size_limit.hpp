// A full disk without needing one: write() fails with EFBIG past a size, for one scope.
#pragma once

#include <sys/resource.h>

#include <csignal>

namespace parapick::testing {

/// Sets RLIMIT_FSIZE to `bytes` (SIGXFSZ ignored, so the write fails instead of the process) and
/// restores it on destruction. Applies to the whole process: use it in single-threaded tests.
struct FileSizeLimit {
  rlimit saved{};
  explicit FileSizeLimit(rlim_t bytes) {
    std::signal(SIGXFSZ, SIG_IGN);
    ::getrlimit(RLIMIT_FSIZE, &saved);
    rlimit lim = saved;
    lim.rlim_cur = bytes;
    ::setrlimit(RLIMIT_FSIZE, &lim);
  }
  ~FileSizeLimit() { ::setrlimit(RLIMIT_FSIZE, &saved); }
  FileSizeLimit(const FileSizeLimit&) = delete;
  FileSizeLimit& operator=(const FileSizeLimit&) = delete;
};

}  // namespace parapick::testing
