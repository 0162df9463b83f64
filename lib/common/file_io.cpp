#include "lib/common/file_io.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <optional>

namespace parapick::common {

namespace fs = std::filesystem;

namespace {

[[noreturn]] void fail(const std::string& path, std::string_view doing, int err) {
  throw FileError(fmt::format("{}: {}: {}", path, doing, std::strerror(err)));
}

// Closes on every path out, so that a daemon that fails a thousand writes keeps its descriptors.
class Fd {
 public:
  explicit Fd(int fd) : fd_(fd) {}
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  ~Fd() {
    if (fd_ >= 0) ::close(fd_);
  }
  int get() const { return fd_; }
  /// Closes now and returns errno of a failed close (0 if it closed).
  int close() {
    const int r = ::close(fd_);
    fd_ = -1;
    return r == 0 ? 0 : errno;
  }

 private:
  int fd_;
};

// Removes the temporary file unless the rename took it.
class TempFile {
 public:
  explicit TempFile(std::string path) : path_(std::move(path)) {}
  TempFile(const TempFile&) = delete;
  TempFile& operator=(const TempFile&) = delete;
  ~TempFile() {
    if (!path_.empty()) ::unlink(path_.c_str());
  }
  const std::string& path() const { return path_; }
  void committed() { path_.clear(); }

 private:
  std::string path_;
};

std::string temp_name(const fs::path& target) {
  static std::atomic<unsigned> counter{0};
  const auto salt = std::chrono::steady_clock::now().time_since_epoch().count() & 0xffffff;
  return (target.parent_path() / fmt::format(".{}.tmp-{}-{}-{:06x}", target.filename().string(),
                                             ::getpid(), counter.fetch_add(1), salt))
      .string();
}

void write_all(int fd, std::string_view bytes, const std::string& path) {
  if (!write_fully(fd, bytes)) fail(path, "cannot write", errno);
}

// A device or a pipe: written through, as a shell's `>` would.
void write_in_place(const std::string& path, std::string_view bytes) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_TRUNC | O_CLOEXEC);
  if (fd < 0) fail(path, "cannot write", errno);
  Fd out(fd);
  write_all(out.get(), bytes, path);
  if (const int e = out.close()) fail(path, "cannot write (close)", e);
}

}  // namespace

bool write_fully(int fd, std::string_view bytes) {
  while (!bytes.empty()) {
    const ssize_t n = ::write(fd, bytes.data(), bytes.size());
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) return false;
    if (n == 0) {  // no progress and no error: never loop on it
      errno = EIO;
      return false;
    }
    bytes.remove_prefix(static_cast<std::size_t>(n));
  }
  return true;
}

std::string read_file(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) fail(path, "cannot open for reading", errno);
  Fd in(fd);
  struct stat st {};
  if (::fstat(in.get(), &st) == 0 && S_ISDIR(st.st_mode))
    throw FileError(path + ": is a directory, expected a file");
  std::string text;
  char buf[1 << 16];
  while (true) {
    const ssize_t n = ::read(in.get(), buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) fail(path, "cannot read", errno);
    if (n == 0) break;
    text.append(buf, static_cast<std::size_t>(n));
  }
  return text;
}

std::string resolve_symlinks(const std::string& path) {
  fs::path p(path);
  for (int hops = 0; hops < 40; ++hops) {
    std::error_code ec;
    if (!fs::is_symlink(fs::symlink_status(p, ec))) return p.string();
    const fs::path to = fs::read_symlink(p, ec);
    if (ec)
      throw FileError(fmt::format("{}: cannot read the symlink: {}", p.string(), ec.message()));
    p = to.is_absolute() ? to : p.parent_path() / to;
  }
  throw FileError(path + ": too many levels of symbolic links (a loop?)");
}

bool stays_inside(std::string_view relative) {
  const fs::path p{std::string(relative)};
  if (relative.empty() || p.is_absolute() || p.has_root_name() || p.has_root_directory())
    return false;
  int depth = 0;
  for (const auto& part : p) {
    if (part == "..") {
      if (--depth < 0) return false;
    } else if (part != "." && !part.empty()) {
      ++depth;
    }
  }
  return depth > 0;
}

void write_file_atomically(const std::string& path, std::string_view bytes,
                           const WriteOptions& options) {
  // What the path finally names decides: a device or a pipe cannot be replaced, only written.
  struct stat old {};
  if (::stat(path.c_str(), &old) == 0 && !S_ISREG(old.st_mode)) {
    if (S_ISDIR(old.st_mode))
      throw FileError(path + ": is a directory, cannot be replaced by a file");
    return write_in_place(path, bytes);
  }
  const fs::path target(resolve_symlinks(path));
  std::optional<struct stat> existing;
  if (::stat(target.c_str(), &old) == 0) {
    existing = old;
    // A rename would get past a read-only file whose directory is writable: honour the mode.
    if (::access(target.c_str(), W_OK) != 0)
      throw FileError(
          fmt::format("{}: is read-only (mode {:04o}); make it writable to let parapick change it",
                      path, old.st_mode & 07777));
  } else if (errno != ENOENT) {
    fail(path, "cannot write", errno);
  }

  // 0600 until the old mode and owner are copied: nobody reads the new content before it is whole.
  // A name left by a crash is skipped, not an error.
  std::optional<TempFile> tmp;
  int fd = -1;
  for (int attempt = 0; fd < 0 && attempt < 100; ++attempt) {
    std::string name = temp_name(target);
    fd = ::open(name.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC,
                existing ? 0600 : options.new_file_mode);
    if (fd >= 0)
      tmp.emplace(std::move(name));
    else if (errno != EEXIST)
      break;
  }
  if (fd < 0)
    fail(path,
         fmt::format("cannot create a file in {}",
                     target.parent_path().empty() ? "." : target.parent_path().string()),
         errno);
  Fd out(fd);
  write_all(out.get(), bytes, path);
  if (existing) {
    struct stat now {};
    if (::fstat(out.get(), &now) != 0) fail(path, "cannot write", errno);
    // Owner first: chown clears set-id bits, the chmod after it puts the mode back whole.
    if ((now.st_uid != existing->st_uid || now.st_gid != existing->st_gid) &&
        ::fchown(out.get(), existing->st_uid, existing->st_gid) != 0 && options.owner_required)
      throw FileError(
          fmt::format("{}: cannot keep its owner {}:{} (this process is {}:{}; write it as its "
                      "owner or as root; "
                      "under parapick.service, chown is not allowed at all): {}",
                      path, existing->st_uid, existing->st_gid, ::geteuid(), ::getegid(),
                      std::strerror(errno)));
    if (::fchmod(out.get(), existing->st_mode & 07777) != 0)
      fail(path, "cannot keep its mode", errno);
  }
  if (::fsync(out.get()) != 0) fail(path, "cannot write (fsync)", errno);
  if (const int e = out.close()) fail(path, "cannot write (close)", e);
  if (::rename(tmp->path().c_str(), target.c_str()) != 0) fail(path, "cannot replace", errno);
  tmp->committed();

  const std::string dir =
      target.parent_path().empty() ? std::string(".") : target.parent_path().string();
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd < 0)
    fail(path, "written, but its directory cannot be opened to make the rename durable", errno);
  Fd d(dfd);
  if (::fsync(d.get()) != 0)
    fail(path,
         "written, but its directory cannot be synced (the rename may not survive a power cut)",
         errno);
}

}  // namespace parapick::common
