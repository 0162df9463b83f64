// Whole-file writes that a crash, a full disk or a symlink cannot turn into half a file, a lost
// mode or owner, or a stray temporary; and the relative-path check replay relies on.
#include "lib/common/file_io.hpp"
#include "tests/support/file_size_limit.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>

namespace parapick::common {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

struct TempDir {
  fs::path path =
      fs::temp_directory_path() / ("parapick-file-io-" + std::to_string(::getpid()) + "-" +
                                   ::testing::UnitTest::GetInstance()->current_test_info()->name());
  TempDir() {
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() { fs::remove_all(path); }
  std::string at(const std::string& name) const { return (path / name).string(); }
  std::vector<std::string> names() const {
    std::vector<std::string> out;
    for (const auto& e : fs::directory_iterator(path)) out.push_back(e.path().filename().string());
    std::sort(out.begin(), out.end());
    return out;
  }
};

using testing::FileSizeLimit;

mode_t mode_of(const std::string& p) {
  struct stat st {};
  ::stat(p.c_str(), &st);
  return st.st_mode & 07777;
}

TEST(AtomicWrite, ReplacesTheWholeFileAndLeavesNoTemporary) {
  TempDir d;
  write_file_atomically(d.at("cell.yaml"), "first\n");
  write_file_atomically(d.at("cell.yaml"), "second\n");
  EXPECT_EQ(read_file(d.at("cell.yaml")), "second\n");
  EXPECT_EQ(d.names(), std::vector<std::string>{"cell.yaml"});
  write_file_atomically(d.at("empty"), "");
  EXPECT_EQ(read_file(d.at("empty")), "");
}

TEST(AtomicWrite, ANewFileGetsTheRequestedModeAnExistingOneKeepsItsOwn) {
  TempDir d;
  const mode_t old_umask = ::umask(022);
  write_file_atomically(d.at("state.json"), "{}", {.new_file_mode = 0640});
  EXPECT_EQ(mode_of(d.at("state.json")), 0640u);
  write_file_atomically(d.at("cell.yaml"), "a");
  EXPECT_EQ(mode_of(d.at("cell.yaml")), 0644u);
  ::chmod(d.at("cell.yaml").c_str(), 0600);
  write_file_atomically(d.at("cell.yaml"), "b");
  EXPECT_EQ(mode_of(d.at("cell.yaml")), 0600u);
  ::chmod(d.at("cell.yaml").c_str(), 0664);
  write_file_atomically(d.at("cell.yaml"), "c");
  EXPECT_EQ(mode_of(d.at("cell.yaml")), 0664u);
  ::umask(old_umask);
}

TEST(AtomicWrite, AnExistingFileKeepsItsOwnerAndGroup) {
  if (::geteuid() != 0) {
    if (std::getenv("CI")) FAIL() << "needs root to give a file to another owner; CI runs as root";
    GTEST_SKIP() << "needs root (giving a file to another owner); CI runs it";
  }
  TempDir d;
  write_file_atomically(d.at("cell.yaml"), "a");
  ASSERT_EQ(::chown(d.at("cell.yaml").c_str(), 4321, 4322), 0);
  write_file_atomically(d.at("cell.yaml"), "b");
  struct stat st {};
  ASSERT_EQ(::stat(d.at("cell.yaml").c_str(), &st), 0);
  EXPECT_EQ(st.st_uid, 4321u);
  EXPECT_EQ(st.st_gid, 4322u);
  EXPECT_EQ(read_file(d.at("cell.yaml")), "b");
}

TEST(AtomicWrite, ASymlinkIsFollowedAndStaysALink) {
  TempDir d;
  fs::create_directories(d.path / "etc" / "parapick");
  fs::create_directories(d.path / "conf");
  write_file_atomically(d.at("conf/cell-7.yaml"), "old");
  fs::create_symlink("../../conf/cell-7.yaml",
                     d.path / "etc" / "parapick" / "cell.yaml");  // relative to its own directory
  fs::create_symlink(d.path / "etc" / "parapick" / "cell.yaml",
                     d.path / "current");  // a link to a link
  write_file_atomically(d.at("current"), "new");
  EXPECT_TRUE(fs::is_symlink(d.path / "current"));
  EXPECT_TRUE(fs::is_symlink(d.path / "etc" / "parapick" / "cell.yaml"));
  EXPECT_EQ(read_file(d.at("conf/cell-7.yaml")), "new");
  EXPECT_EQ(read_file(d.at("current")), "new");
  EXPECT_EQ(d.names(), (std::vector<std::string>{"conf", "current", "etc"}));
  EXPECT_EQ(std::distance(fs::directory_iterator(d.path / "conf"), fs::directory_iterator()), 1);

  fs::create_symlink("loop-b", d.path / "loop-a");
  fs::create_symlink("loop-a", d.path / "loop-b");
  EXPECT_THAT([&] { write_file_atomically(d.at("loop-a"), "x"); },
              ::testing::ThrowsMessage<FileError>(HasSubstr("too many levels of symbolic links")));
}

TEST(AtomicWrite, AFailedWriteLeavesTheOldContentAndNoTemporary) {
  TempDir d;
  write_file_atomically(d.at("cell.yaml"), "old content\n");
  {
    FileSizeLimit full(64);  // the disk fills after 64 bytes
    try {
      write_file_atomically(d.at("cell.yaml"), std::string(4096, 'x'));
      ADD_FAILURE() << "the write past the limit succeeded";
    } catch (const FileError& e) {
      EXPECT_THAT(e.what(), HasSubstr(d.at("cell.yaml") + ": cannot write: File too large"));
    }
  }
  EXPECT_EQ(read_file(d.at("cell.yaml")), "old content\n");
  EXPECT_EQ(d.names(), std::vector<std::string>{"cell.yaml"});
}

TEST(AtomicWrite, WhereItCannotWriteItSaysWhereAndWhy) {
  TempDir d;
  EXPECT_THAT([&] { write_file_atomically(d.at("no-such-dir/cell.yaml"), "x"); },
              ::testing::ThrowsMessage<FileError>(
                  HasSubstr("no-such-dir/cell.yaml: cannot create a file in")));
  fs::create_directories(d.path / "a-directory");
  EXPECT_THAT([&] { write_file_atomically(d.at("a-directory"), "x"); },
              ::testing::ThrowsMessage<FileError>(HasSubstr("is a directory")));
  EXPECT_THAT([&] { read_file(d.at("missing.yaml")); },
              ::testing::ThrowsMessage<FileError>(
                  HasSubstr("missing.yaml: cannot open for reading: No such file or directory")));
  EXPECT_THAT([&] { read_file(d.at("a-directory")); },
              ::testing::ThrowsMessage<FileError>(HasSubstr("is a directory")));
  EXPECT_EQ(d.names(), std::vector<std::string>{"a-directory"});
}

TEST(AtomicWrite, ADeviceOrALinkToOneIsWrittenThroughNotReplaced) {
  TempDir d;
  write_file_atomically("/dev/null", "report\n");
  fs::create_symlink("/dev/null", d.path / "out.html");
  write_file_atomically(d.at("out.html"), "report\n");
  struct stat st {};
  ASSERT_EQ(::stat("/dev/null", &st), 0);
  EXPECT_TRUE(S_ISCHR(st.st_mode)) << "/dev/null was replaced by a regular file";
  EXPECT_TRUE(fs::is_symlink(d.path / "out.html"));
}

TEST(AtomicWrite, AReadOnlyFileIsRefusedUnlessThisProcessMayWriteIt) {
  TempDir d;
  write_file_atomically(d.at("cell.yaml"), "old");
  ::chmod(d.at("cell.yaml").c_str(), 0444);
  if (::geteuid() == 0) {  // root may write any file: so may parapick run as root
    write_file_atomically(d.at("cell.yaml"), "new");
    EXPECT_EQ(read_file(d.at("cell.yaml")), "new");
    EXPECT_EQ(mode_of(d.at("cell.yaml")), 0444u);
  } else {
    EXPECT_THAT([&] { write_file_atomically(d.at("cell.yaml"), "new"); },
                ::testing::ThrowsMessage<FileError>(HasSubstr("is read-only (mode 0444)")));
    EXPECT_EQ(read_file(d.at("cell.yaml")), "old");
  }
  EXPECT_EQ(d.names(), std::vector<std::string>{"cell.yaml"});
}

TEST(StaysInside, RelativePathsThatNeverClimbOut) {
  for (const char* yes :
       {"frame-0001.png", "frames/0001.png", "./a.png", "a/../b.png", "a/./b/../c.png"})
    EXPECT_TRUE(stays_inside(yes)) << yes;
  for (const char* no : {"", ".", "..", "../a.png", "a/../../b.png", "/etc/passwd", "a/..", "./.."})
    EXPECT_FALSE(stays_inside(no)) << no;
}

}  // namespace
}  // namespace parapick::common
