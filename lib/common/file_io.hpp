// Whole files in and out. Writing replaces a file atomically and durably: a reader, a crash or a
// power cut sees the old content or the new, never half of either, and never a file whose mode or
// owner changed behind the operator's back.
//
// Thread-safety: the functions share no state; two threads writing the same path at once each
// produce a whole file, the later rename wins.
#pragma once

#include <sys/types.h>
#include <stdexcept>
#include <string>
#include <string_view>

namespace parapick::common {

/// A file that cannot be read or written. what() names the path, what was being done and the
/// system's reason ("cell.yaml: cannot write: No space left on device").
class FileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The whole file. Throws FileError naming the path (missing, a directory, unreadable).
std::string read_file(const std::string& path);

struct WriteOptions {
  /// Permissions of a file that does not exist yet (the process umask applies). An existing
  /// file keeps its own mode, owner and group.
  mode_t new_file_mode = 0644;
  /// An existing file owned by someone else: true refuses the write (an operator's file must not
  /// change hands); false lets this process take it over (its own state file, say, left behind by
  /// a run as root).
  bool owner_required = true;
};

/// Replaces the file at `path` with `bytes`. Something that is not a regular file (a device such
/// as /dev/null, a pipe such as /dev/stdout) is written in place instead, since it cannot be
/// replaced. A regular file:
///   1. a symlink is followed to its final target, which is what gets replaced (the link stays);
///   2. a temporary file is created beside that target (same directory, so the rename is atomic),
///      written in full and fsync'ed; an existing target's mode, owner and group are copied to it;
///   3. it is renamed over the target, and the directory is fsync'ed so the rename is durable.
/// On any failure before the rename, the temporary file is removed and the target is untouched.
/// Throws FileError: the directory is missing or not writable, the file is read-only (its mode
/// has no write bit for this process), the disk is full, the owner cannot be kept (only root may
/// give a file away; see owner_required), a symlink loop. A failure of the final directory
/// sync is reported too: the new content is in place, its durability is not certain.
void write_file_atomically(const std::string& path, std::string_view bytes,
                           const WriteOptions& options = {});

/// Writes all of `bytes` to `fd`, through partial writes and EINTR. False on failure, with errno
/// set (a full disk: ENOSPC or EFBIG); what was written before the failure stays written.
bool write_fully(int fd, std::string_view bytes);

/// Where a write of `path` lands: its symlinks followed (relative links against their own
/// directory, at most 40 hops). A path that is no link is returned unchanged. Throws FileError on
/// a loop.
std::string resolve_symlinks(const std::string& path);

/// True when `relative`, joined to a directory, names something inside it: not absolute, no
/// ".." that climbs out, not empty. Pure (no file system access).
bool stays_inside(std::string_view relative);

}  // namespace parapick::common
