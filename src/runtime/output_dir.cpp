#include "locoman/runtime/output_dir.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>
#include <iostream>
#include <streambuf>

#include "locoman/core/error.hpp"
#include "locoman/runtime/run_report.hpp"

namespace locoman {
namespace {

namespace fs = std::filesystem;

constexpr const char* kSummary = "summary.json";

std::vector<std::string>& deferredMessages() {
  static std::vector<std::string> m;
  return m;
}

/// The path with every symlink of its existing part resolved and `.`/`..`
/// removed; the lexical absolute path if that fails.
fs::path resolved(const std::string& p) {
  std::error_code ec;
  fs::path a = fs::absolute(p, ec);
  if (ec) return fs::path(p).lexically_normal();
  fs::path c = fs::weakly_canonical(a, ec);
  return ec ? a.lexically_normal() : c;
}

bool isRoot(const fs::path& p) { return !p.empty() && p == p.root_path(); }

/// Whether errno `e` of a write or create means the storage is exhausted or
/// failing (a failed run, exit 1) rather than a path that cannot be an output.
bool isStorageFailure(int e) { return e == ENOSPC || e == EDQUOT || e == EIO || e == EFBIG; }

std::string errnoText(int e) { return e ? std::strerror(e) : "write failed"; }

/// Writes all `n` bytes (retrying short writes and EINTR); returns 0 or the errno.
int writeAll(int fd, const char* p, std::size_t n) {
  while (n > 0) {
    const ssize_t w = ::write(fd, p, n);
    if (w < 0 && errno == EINTR) continue;
    if (w < 0) return errno;
    if (w == 0) return ENOSPC;
    p += w;
    n -= static_cast<std::size_t>(w);
  }
  return 0;
}

void removeIfPresent(const std::string& path) {
  if (std::remove(path.c_str()) != 0 && errno != ENOENT)
    throw Error("cannot remove the previous run's " + path + ": " + std::strerror(errno));
}

void makeFolders(const std::string& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw Error("cannot create output folder " + dir + ": " + ec.message());
}

}  // namespace

const std::vector<std::string>& simulationOutputs() {
  static const std::vector<std::string> kNames = {"summary.json", "timeseries.csv", "can.log", "view.json", "run.lmlog"};
  return kNames;
}

void validateOutputDir(const std::string& dir) {
  if (dir.empty()) throw Error("an empty path is not an output folder");
  std::error_code ec;
  const fs::path lexical = fs::absolute(dir, ec).lexically_normal();
  if (!ec && isRoot(lexical)) throw Error("refusing to write run outputs into the filesystem root");
  // Through a symlink (`--out link` with link -> /) or /proc/self/root the folder is still the root.
  const fs::path real = resolved(dir);
  if (isRoot(real))
    throw Error("refusing to write run outputs into the filesystem root (" + dir + " resolves to " + real.string() + ")");
  struct stat st {};
  if (stat(dir.c_str(), &st) == 0 && !S_ISDIR(st.st_mode)) throw Error(dir + " exists and is not a folder");
}

void refuseInputPaths(const std::string& label, const std::string& output, const std::vector<std::string>& inputs) {
  struct stat out_st {};
  const bool out_exists = ::stat(output.c_str(), &out_st) == 0;
  const fs::path out_real = resolved(output);
  for (const std::string& input : inputs) {
    if (input.empty()) continue;
    struct stat in_st {};
    const bool in_exists = ::stat(input.c_str(), &in_st) == 0;
    const bool same = out_exists && in_exists ? out_st.st_dev == in_st.st_dev && out_st.st_ino == in_st.st_ino
                                              : out_real == resolved(input);
    if (!same) continue;
    if (input == output) throw Error(label + output + " is an input of this command: refusing to overwrite it");
    throw Error(label + output + " is the same file as the input " + input + ": refusing to overwrite it");
  }
}

void writeOutputFile(const std::string& path, const std::string& text) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw RunFailure("cannot write " + path + ": " + std::strerror(errno));
  int e = writeAll(fd, text.data(), text.size());
  if (::close(fd) != 0 && e == 0) e = errno;
  if (e != 0) {
    std::remove(path.c_str());  // no truncated file survives
    throw RunFailure("cannot write " + path + ": " + errnoText(e));
  }
}

void writeFileAtomically(const std::string& path, const std::string& text) {
  AtomicFile f(path);
  f.stream() << text;
  f.commit();
}

std::vector<std::string> takeDeferredOutputMessages() {
  std::vector<std::string> m;
  m.swap(deferredMessages());
  return m;
}

// ---------------------------------------------------------------- AtomicFile

/// A stream buffer over a file descriptor that keeps the first errno of a
/// failed write (std::ofstream loses it).
class AtomicFile::Buffer : public std::streambuf {
 public:
  explicit Buffer(int fd) : fd_(fd) { setp(data_, data_ + sizeof data_); }
  int error() const { return error_; }
  bool drain() {
    if (error_ == 0) error_ = writeAll(fd_, pbase(), static_cast<std::size_t>(pptr() - pbase()));
    setp(data_, data_ + sizeof data_);
    return error_ == 0;
  }

 protected:
  int_type overflow(int_type c) override {
    if (!drain()) return traits_type::eof();
    if (!traits_type::eq_int_type(c, traits_type::eof())) {
      *pptr() = traits_type::to_char_type(c);
      pbump(1);
    }
    return traits_type::not_eof(c);
  }
  int sync() override { return drain() ? 0 : -1; }

 private:
  int fd_;
  int error_ = 0;
  char data_[64 * 1024];
};

AtomicFile::AtomicFile(std::string path, const std::vector<std::string>& inputs, const std::string& label)
    : path_(std::move(path)) {
  if (path_.empty()) throw Error(label + "an empty path is not an output file");
  const std::string where = label + path_ + ": ";
  struct stat st {};
  const bool exists = ::stat(path_.c_str(), &st) == 0;
  if (exists && S_ISDIR(st.st_mode)) throw Error(where + "is a folder, not a file");
  refuseInputPaths(label, path_, inputs);
  if (exists && !S_ISREG(st.st_mode)) {
    // A terminal, a pipe, /dev/null: written in place (it cannot be replaced by a rename).
    target_ = path_;
    fd_ = ::open(path_.c_str(), O_WRONLY | O_CLOEXEC);
    if (fd_ < 0) throw Error(where + "cannot open it for writing: " + std::strerror(errno));
  } else {
    // Through a symlink: write next to its target and replace the target, so the link stays.
    struct stat lst {};
    target_ = ::lstat(path_.c_str(), &lst) == 0 && S_ISLNK(lst.st_mode) ? resolved(path_).string() : path_;
    partial_ = target_ + ".partial";
    refuseInputPaths(label, partial_, inputs);
    // A stale partial file (or a symlink put there) is replaced, never written through.
    struct stat pst {};
    if (::lstat(partial_.c_str(), &pst) == 0 && ::unlink(partial_.c_str()) != 0 && errno != ENOENT)
      throw Error(where + "cannot remove the stale " + partial_ + ": " + std::strerror(errno));
    fd_ = ::open(partial_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
    if (fd_ < 0) {
      const int e = errno;
      const std::string m = where + "cannot create " + partial_ + ": " + std::strerror(e);
      if (isStorageFailure(e)) throw RunFailure(m);
      throw Error(m);
    }
  }
  buffer_ = std::make_unique<Buffer>(fd_);
  stream_ = std::make_unique<std::ostream>(buffer_.get());
}

AtomicFile::~AtomicFile() {
  if (!committed_) discard();
}

std::ostream& AtomicFile::stream() { return *stream_; }

std::string AtomicFile::error() const {
  if (!buffer_ || buffer_->error() == 0) return "";
  return failure("cannot write " + (partial_.empty() ? path_ : partial_), buffer_->error());
}

std::string AtomicFile::failure(const std::string& what, int e) const {
  const std::string m = what + ": " + errnoText(e);
  return partial_.empty() ? m : m + " (" + partial_ + " removed; " + path_ + " is unchanged)";
}

void AtomicFile::discard() noexcept {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  if (!partial_.empty()) ::unlink(partial_.c_str());
}

void AtomicFile::commit() {
  if (committed_) return;
  const std::string written = partial_.empty() ? path_ : partial_;
  stream_->flush();
  int e = buffer_->drain() ? 0 : buffer_->error();
  if (e == 0 && !*stream_) e = EIO;
  if (::close(fd_) != 0 && e == 0) e = errno;
  fd_ = -1;
  if (e != 0) {
    discard();
    throw RunFailure(failure("cannot write " + written, e));
  }
  if (!partial_.empty() && std::rename(partial_.c_str(), target_.c_str()) != 0) {
    e = errno;
    discard();
    throw RunFailure(failure("cannot rename " + partial_ + " to " + target_, e));
  }
  committed_ = true;
}

// ---------------------------------------------------------------- OutputDir

OutputDir::OutputDir(std::string dir, std::vector<std::string> names, const std::vector<std::string>& inputs)
    : dir_(std::move(dir)), names_(std::move(names)) {
  validateOutputDir(dir_);
  // Nothing in the folder may be an input: opening removes stale outputs, a run truncates its partial files.
  refuseInputPaths("", dir_ + "/" + kLockName, inputs);
  for (const std::string& n : names_) {
    refuseInputPaths("", finalPath(n), inputs);
    refuseInputPaths("", partialPath(n), inputs);
  }
  makeFolders(dir_);  // a folder that cannot be made is bad input (Error), like a bad path
  lock();
  try {
    for (const std::string& n : names_) {
      removeIfPresent(finalPath(n));
      removeIfPresent(partialPath(n));
    }
  } catch (...) {
    ::close(lock_fd_);
    throw;
  }
}

void OutputDir::lock() {
  const std::string path = dir_ + "/" + kLockName;
  // Read-only: flock needs no write access, and the folder's file system is not kept busy for writing.
  lock_fd_ = ::open(path.c_str(), O_RDONLY | O_CREAT | O_CLOEXEC | O_NOFOLLOW, 0644);
  if (lock_fd_ < 0) throw Error("cannot create the lock file " + path + ": " + std::strerror(errno));
  if (::flock(lock_fd_, LOCK_EX | LOCK_NB) != 0) {
    const int e = errno;
    char pid[32] = {0};
    const ssize_t n = ::pread(lock_fd_, pid, sizeof pid - 1, 0);
    std::string holder = n > 0 ? std::string(pid, static_cast<std::size_t>(n)) : "";
    while (!holder.empty() && (holder.back() == '\n' || holder.back() == ' ')) holder.pop_back();
    ::close(lock_fd_);
    lock_fd_ = -1;
    if (e == EWOULDBLOCK)
      throw Error("output folder " + dir_ + " is in use by another locoman run" +
                  (holder.empty() ? std::string() : " (pid " + holder + ")") + " that holds " + path +
                  ": two runs into one folder would mix their files; wait for it to end or choose another --out");
    throw Error("cannot lock " + path + ": " + std::strerror(e));
  }
  // Who holds it, for the message of a second run (information only; the lock is the flock).
  const std::string me = std::to_string(::getpid()) + "\n";
  const int w = ::open(path.c_str(), O_WRONLY | O_TRUNC | O_CLOEXEC | O_NOFOLLOW);
  if (w >= 0) {
    (void)writeAll(w, me.data(), me.size());
    ::close(w);
  }
}

OutputDir::~OutputDir() {
  if (!committed_ && !failed_)
    fail("the run stopped before its outputs were complete (see the command's error message)");
  if (lock_fd_ >= 0) ::close(lock_fd_);  // releases the flock; DIR/.lock stays (removing it would race a new run)
}

void OutputDir::check(const std::string& name) const {
  if (std::find(names_.begin(), names_.end(), name) == names_.end())
    throw Error("output folder: '" + name + "' is not one of the declared outputs");
}

std::string OutputDir::finalPath(const std::string& name) const { return dir_ + "/" + name; }

std::string OutputDir::partialPath(const std::string& name) const {
  check(name);
  return dir_ + "/." + name + ".partial";
}

void OutputDir::write(const std::string& name, const std::string& text) { writeOutputFile(partialPath(name), text); }

void OutputDir::commit() {
  if (failed_) throw RunFailure("output folder " + dir_ + ": commit after fail");
  std::vector<std::string> order = names_;
  // summary.json last: its presence says the set is complete.
  std::stable_partition(order.begin(), order.end(), [](const std::string& n) { return n != kSummary; });
  for (const std::string& n : order) {
    const std::string from = partialPath(n), to = finalPath(n);
    struct stat st {};
    if (stat(from.c_str(), &st) != 0) continue;  // an output this run did not produce
    if (std::rename(from.c_str(), to.c_str()) != 0)
      throw RunFailure("cannot rename " + from + " to " + to + ": " + std::strerror(errno));
  }
  committed_ = true;
}

void OutputDir::fail(const std::string& reason) noexcept {
  failed_ = true;
  try {
    // Outputs first: on a full disk that frees the room the failure marker needs.
    for (const std::string& n : names_) {
      std::remove(partialPath(n).c_str());
      std::remove(finalPath(n).c_str());
    }
    writeFileAtomically(finalPath(kSummary), std::string("{\n  \"ok\": false,\n  \"failed\": true,\n  \"error\": ") +
                                                  jsonString(reason) + "\n}\n");
  } catch (const std::exception& e) {
    const std::string m = "output folder " + dir_ + ": cannot mark the run failed: " + e.what();
    try {
      // During unwinding the command's own (primary) error is not printed yet: print this after it.
      if (std::uncaught_exceptions() > 0)
        deferredMessages().push_back(m);
      else
        std::cerr << m << "\n";
    } catch (...) {
    }
  }
}

}  // namespace locoman
