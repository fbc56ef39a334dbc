#include "wearmap/core/atomic_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "wearmap/core/error.hpp"

namespace wearmap {
namespace fs = std::filesystem;

AtomicFile::AtomicFile(fs::path target, bool binary) : target_(std::move(target)) {
  tmp_ = target_;
  tmp_ += ".tmp-" + std::to_string(::getpid());
  out_.open(tmp_, binary ? std::ios::binary | std::ios::out | std::ios::trunc : std::ios::out | std::ios::trunc);
  if (!out_) throw Error(target_.string(), std::string("cannot open for writing: ") + std::strerror(errno));
}

AtomicFile::~AtomicFile() {
  if (!committed_) {
    out_.close();
    std::error_code ec;
    fs::remove(tmp_, ec);
  }
}

void AtomicFile::commit() {
  out_.flush();
  if (!out_) throw Error(target_.string(), "write failed (disk full?)");
  out_.close();
  if (out_.fail()) throw Error(target_.string(), "closing the file failed");
  std::error_code ec;
  fs::rename(tmp_, target_, ec);
  if (ec) throw Error(target_.string(), "cannot rename temporary file into place: " + ec.message());
  committed_ = true;
}

void write_file_atomic(const fs::path& path, const std::string& content) {
  AtomicFile f(path);
  f.stream().write(content.data(), static_cast<std::streamsize>(content.size()));
  f.commit();
}

std::string read_file(const fs::path& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw Error(path.string(), "is a directory, not a file");
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw Error(path.string(), std::string("cannot open: ") + std::strerror(errno));
  // One buffer of the file's size, filled by read() (a stringstream grew and copied it several
  // times over: page faults, expensive on this project's VM, for the 2.7 MB imu.csv of a 65 s walk);
  // whatever is not a regular file (a pipe) or grows meanwhile is read on until EOF.
  struct stat st {};
  std::string out;
  if (::fstat(fd, &st) == 0 && S_ISREG(st.st_mode) && st.st_size > 0) out.resize(static_cast<size_t>(st.st_size) + 1);
  if (out.empty()) out.resize(65536);
  size_t n = 0;
  for (;;) {
    if (n == out.size()) out.resize(2 * out.size());
    const ssize_t r = ::read(fd, out.data() + n, out.size() - n);
    if (r == 0) break;
    if (r < 0) {
      if (errno == EINTR) continue;
      const int err = errno;
      ::close(fd);
      throw Error(path.string(), std::string("read failed: ") + std::strerror(err));
    }
    n += static_cast<size_t>(r);
  }
  ::close(fd);
  out.resize(n);
  return out;
}

}  // namespace wearmap
