// write_file_atomically and PendingFile: the order of the system calls, and that a failure at
// any of them leaves the target untouched and no temporary file, through the FileSystemCalls
// seam (each case for the unnamed O_TMPFILE path and for the named fallback).
#include <fcntl.h>
#include <signal.h>
#include <sys/mount.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "common/atomic_write.h"
#include "test_util.h"

namespace {

namespace fs = std::filesystem;
using diorama::FileSystemCalls;
using diorama::testing::TempDir;

// Records each call by name and fails the one named `fail` with `error`. With `no_tmpfile`
// the O_TMPFILE open fails as on a file system without it, so the named fallback runs.
class RecordingCalls : public FileSystemCalls {
 public:
  std::vector<std::string> log;
  std::string fail;
  int error = EIO;
  bool no_tmpfile = false;

  int open_at(int dirfd, const char* path, int flags, mode_t mode) override {
    const bool tmpfile = (flags & O_TMPFILE) == O_TMPFILE;
    log.push_back(tmpfile ? "open_tmpfile" : "open_named");
    if (tmpfile && no_tmpfile) return failed(EOPNOTSUPP);
    if (fail == log.back()) return failed(error);
    return FileSystemCalls::open_at(dirfd, path, flags, mode);
  }
  ssize_t write(int fd, const void* data, std::size_t size) override {
    // Short writes, so the loop that finishes a write is exercised too.
    if (record("write")) return failed(error);
    return FileSystemCalls::write(fd, data, std::min<std::size_t>(size, 3));
  }
  int fsync(int fd) override { return record("fsync") ? failed(error) : FileSystemCalls::fsync(fd); }
  int close(int fd) override {
    if (record("close")) {
      FileSystemCalls::close(fd);  // Linux closes the descriptor even when close reports an error
      return failed(error);
    }
    return FileSystemCalls::close(fd);
  }
  int link_at(int a, const char* from, int b, const char* to, int flags) override {
    return record("link") ? failed(error) : FileSystemCalls::link_at(a, from, b, to, flags);
  }
  int rename_at(int a, const char* from, int b, const char* to) override {
    return record("rename") ? failed(error) : FileSystemCalls::rename_at(a, from, b, to);
  }
  int unlink_at(int dirfd, const char* path, int flags) override {
    log.push_back("unlink");
    return FileSystemCalls::unlink_at(dirfd, path, flags);
  }

  std::size_t size() const { return log.size(); }
  std::size_t first(const std::string& name) const {
    return static_cast<std::size_t>(std::find(log.begin(), log.end(), name) - log.begin());
  }
  std::size_t last(const std::string& name) const {
    const auto it = std::find(log.rbegin(), log.rend(), name);
    return it == log.rend() ? log.size() : static_cast<std::size_t>(log.rend() - it - 1);
  }
  std::string joined() const {
    std::string s;
    for (const auto& c : log) s += c + " ";
    return s;
  }

 private:
  bool record(const char* name) {
    log.push_back(name);
    return fail == name;
  }
  static int failed(int e) {
    errno = e;
    return -1;
  }
};

std::vector<std::string> names_in(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

std::vector<std::uint8_t> bytes_of(const std::string& s) { return {s.begin(), s.end()}; }

// Whether the system's temporary folder takes O_TMPFILE (overlayfs before Linux 6.6 does not).
bool unnamed_temporaries_work() {
  FileSystemCalls real;
  auto probe = diorama::PendingFile::create(fs::temp_directory_path() / "diorama-probe", real);
  return probe.ok() && (*probe)->unnamed();
}

class AtomicWrite : public ::testing::TestWithParam<bool> {
 protected:
  void SetUp() override {
    if (!GetParam() && !unnamed_temporaries_work()) {
      GTEST_SKIP() << "the temporary folder's file system has no O_TMPFILE; the Named cases still run";
    }
  }

  // The parameter: true for the named fallback.
  RecordingCalls calls_for_param() {
    RecordingCalls c;
    c.no_tmpfile = GetParam();
    return c;
  }
};

INSTANTIATE_TEST_SUITE_P(Paths, AtomicWrite, ::testing::Values(false, true),
                         [](const ::testing::TestParamInfo<bool>& p) { return p.param ? "Named" : "Unnamed"; });

TEST_P(AtomicWrite, WritesThenFsyncsThenClosesThenRenames) {
  TempDir tmp;
  RecordingCalls calls = calls_for_param();
  const auto target = tmp / "out.bin";
  ASSERT_TRUE(diorama::write_file_atomically(target, bytes_of("hello, world"), calls)) << calls.joined();
  EXPECT_EQ(diorama::testing::read_bytes(target), bytes_of("hello, world"));
  EXPECT_EQ(names_in(tmp.path()), std::vector<std::string>{"out.bin"});

  const std::string order = calls.joined();
  ASSERT_LT(calls.last("write"), calls.size()) << order;
  ASSERT_LT(calls.first("rename"), calls.size()) << order;
  EXPECT_LT(calls.last("write"), calls.first("fsync")) << order;
  EXPECT_LT(calls.first("fsync"), calls.first("close")) << order;
  EXPECT_LT(calls.first("close"), calls.first("rename")) << order;
  EXPECT_EQ(calls.last("rename"), calls.size() - 1) << order;
  if (GetParam()) {
    EXPECT_EQ(calls.first("link"), calls.size()) << "the named path links nothing: " << order;
  } else {
    // An unnamed file can only be linked while open: after fsync, before close.
    EXPECT_LT(calls.first("fsync"), calls.first("link")) << order;
    EXPECT_LT(calls.first("link"), calls.first("close")) << order;
    EXPECT_EQ(calls.first("open_named"), calls.size()) << order;
  }
}

TEST_P(AtomicWrite, ReplacesAnExistingTarget) {
  TempDir tmp;
  RecordingCalls calls = calls_for_param();
  const auto target = tmp.write("out.bin", "old contents");
  ASSERT_TRUE(diorama::write_file_atomically(target, bytes_of("new"), calls)) << calls.joined();
  EXPECT_EQ(diorama::testing::read_bytes(target), bytes_of("new"));
  EXPECT_EQ(names_in(tmp.path()), std::vector<std::string>{"out.bin"});
}

// Each failure, with an existing target and without one.
TEST_P(AtomicWrite, AFailedCallLeavesTheTargetUntouchedAndNoTemporary) {
  struct Case {
    const char* call;
    int error;
    const char* message;
  };
  std::vector<Case> cases = {{"write", ENOSPC, "cannot write: No space left on device"},
                             {"fsync", EIO, "cannot flush to disk: Input/output error"},
                             {"close", EIO, "cannot close: Input/output error"},
                             {"rename", EXDEV, "cannot rename the temporary file into place"}};
  if (!GetParam()) cases.push_back({"link", EMLINK, "cannot give the temporary file a name"});
  else cases.push_back({"open_named", EACCES, "cannot create a temporary file in"});
  for (const Case& c : cases) {
    for (bool existing : {true, false}) {
      SCOPED_TRACE(std::string(c.call) + (existing ? ", existing target" : ", new target"));
      TempDir tmp;
      RecordingCalls calls = calls_for_param();
      calls.fail = c.call;
      calls.error = c.error;
      const auto target = tmp / "out.bin";
      if (existing) tmp.write("out.bin", "old contents");
      const auto failure = diorama::write_file_atomically(target, bytes_of("new contents"), calls);
      ASSERT_FALSE(failure) << calls.joined();
      EXPECT_NE(failure.error().find(c.message), std::string::npos) << failure.error();
      if (existing) {
        EXPECT_EQ(diorama::testing::read_bytes(target), bytes_of("old contents"));
        EXPECT_EQ(names_in(tmp.path()), std::vector<std::string>{"out.bin"}) << calls.joined();
      } else {
        EXPECT_EQ(names_in(tmp.path()), std::vector<std::string>{}) << calls.joined();
      }
      // The descriptor is closed once, whatever failed (and none was opened if the open failed).
      EXPECT_EQ(std::count(calls.log.begin(), calls.log.end(), "close"), std::string(c.call) == "open_named" ? 0 : 1)
          << calls.joined();
    }
  }
}

TEST_P(AtomicWrite, AnAbandonedPendingFileLeavesNothing) {
  TempDir tmp;
  RecordingCalls calls = calls_for_param();
  const auto target = tmp.write("out.bin", "old");
  {
    auto created = diorama::PendingFile::create(target, calls);
    ASSERT_TRUE(created.ok());
    auto& file = **created;
    EXPECT_EQ(file.unnamed(), !GetParam());
    ASSERT_TRUE(file.write(bytes_of("half")));
  }
  EXPECT_EQ(diorama::testing::read_bytes(target), bytes_of("old"));
  EXPECT_EQ(names_in(tmp.path()), std::vector<std::string>{"out.bin"});
}

TEST_P(AtomicWrite, AChildCanWriteThroughPathForChild) {
  // What the video writer does: another process opens the file by the given path, as its own
  // descriptor 3, and writes it.
  TempDir tmp;
  RecordingCalls calls = calls_for_param();
  const auto target = tmp / "child.bin";
  auto created = diorama::PendingFile::create(target, calls);
  ASSERT_TRUE(created.ok());
  auto& file = **created;
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    if (::dup2(file.fd(), 3) < 0) ::_exit(2);
    const int fd = ::open(file.path_for_child(3).c_str(), O_WRONLY | O_TRUNC);
    ::_exit(fd >= 0 && ::write(fd, "from the child", 14) == 14 ? 0 : 1);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << file.path_for_child(3);
  EXPECT_FALSE(fs::exists(target));  // not before commit
  ASSERT_TRUE(file.commit());
  EXPECT_EQ(diorama::testing::read_bytes(target), bytes_of("from the child"));
  EXPECT_EQ(names_in(tmp.path()), std::vector<std::string>{"child.bin"});
}

TEST(AtomicWrite, UsesAnUnnamedTemporaryWhereTheFileSystemAllows) {
  TempDir tmp;
  RecordingCalls calls;
  ASSERT_TRUE(diorama::write_file_atomically(tmp / "a.bin", bytes_of("x"), calls));
  if (calls.first("open_named") < calls.size()) {
    GTEST_SKIP() << "the temporary folder's file system has no O_TMPFILE: " << calls.joined();
  }
  EXPECT_EQ(calls.first("open_tmpfile"), 0u) << calls.joined();
}

// SIGKILL cannot be caught, so only an unnamed temporary can promise to leave nothing. The
// child kills itself at a call, as a user's kill -9 would land there.
TEST(AtomicWrite, ASigkillBeforeTheNameLeavesNothing) {
  struct KillAt : FileSystemCalls {
    std::string at;
    void maybe_die(const char* here) {
      if (at == here) ::kill(::getpid(), SIGKILL);
    }
    ssize_t write(int fd, const void* data, std::size_t size) override {
      maybe_die("write");
      return FileSystemCalls::write(fd, data, size);
    }
    int fsync(int fd) override {
      maybe_die("fsync");
      return FileSystemCalls::fsync(fd);
    }
    int link_at(int a, const char* from, int b, const char* to, int flags) override {
      maybe_die("link");
      return FileSystemCalls::link_at(a, from, b, to, flags);
    }
  };
  for (const char* at : {"write", "fsync", "link"}) {
    SCOPED_TRACE(at);
    TempDir tmp;
    tmp.write("out.pack", "old pack");
    if (!unnamed_temporaries_work()) GTEST_SKIP() << "the temporary folder's file system has no O_TMPFILE";
    const pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      KillAt calls;
      calls.at = at;
      const std::vector<std::uint8_t> bytes(1 << 20, 'n');
      (void)diorama::write_file_atomically(tmp / "out.pack", bytes, calls);
      ::_exit(0);
    }
    int status = 0;
    ASSERT_EQ(::waitpid(pid, &status, 0), pid);
    ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL) << status;
    EXPECT_EQ(names_in(tmp.path()), std::vector<std::string>{"out.pack"});
    EXPECT_EQ(diorama::testing::read_bytes(tmp / "out.pack"), bytes_of("old pack"));
  }
}

TEST(AtomicWrite, ALongTargetNameStillFits) {
  // 250 bytes: the temporary's name, "." + name + ".tmp-" + digits, would pass NAME_MAX.
  TempDir tmp;
  for (bool named : {false, true}) {
    RecordingCalls calls;
    calls.no_tmpfile = named;
    const auto target = tmp / (std::string(246, 'n') + ".png");
    const auto failure = diorama::write_file_atomically(target, bytes_of("long"), calls);
    ASSERT_TRUE(failure) << failure.error();
    EXPECT_EQ(diorama::testing::read_bytes(target), bytes_of("long"));
  }
}

TEST(AtomicWrite, MissingFolderAndFolderTargetFail) {
  TempDir tmp;
  auto failure = diorama::write_file_atomically(tmp / "no" / "such" / "x.bin", bytes_of("x"));
  ASSERT_FALSE(failure);
  EXPECT_NE(failure.error().find("cannot create a temporary file in"), std::string::npos) << failure.error();
  fs::create_directories(tmp / "dir" / "inside");
  failure = diorama::write_file_atomically(tmp / "dir", bytes_of("x"));
  ASSERT_FALSE(failure);
  EXPECT_NE(failure.error().find("rename"), std::string::npos) << failure.error();
  EXPECT_EQ(names_in(tmp.path()), std::vector<std::string>{"dir"});
  EXPECT_EQ(names_in(tmp / "dir"), std::vector<std::string>{"inside"});
}

// A real full file system, where one can be mounted (root in a container that allows it).
TEST(AtomicWrite, RealFullFileSystemLeavesTheOldFile) {
  TempDir tmp;
  const auto mnt = tmp / "tiny";
  fs::create_directory(mnt);
  if (::mount("tmpfs", mnt.c_str(), "tmpfs", 0, "size=64k") != 0) {
    GTEST_SKIP() << "cannot mount a 64 KiB tmpfs to fill (" << std::strerror(errno)
                 << "); the fault-injected ENOSPC case covers the logic";
  }
  const auto target = mnt / "out.bin";
  {
    std::vector<std::uint8_t> old(16 * 1024, 'o');
    ASSERT_TRUE(diorama::write_file_atomically(target, old));
  }
  const std::vector<std::uint8_t> big(256 * 1024, 'n');
  const auto failure = diorama::write_file_atomically(target, big);
  const auto names = names_in(mnt);
  const auto size = fs::file_size(target);
  ::umount2(mnt.c_str(), MNT_DETACH);
  ASSERT_FALSE(failure);
  EXPECT_NE(failure.error().find("No space left on device"), std::string::npos) << failure.error();
  EXPECT_EQ(names, std::vector<std::string>{"out.bin"});
  EXPECT_EQ(size, 16u * 1024u);
}

}  // namespace
