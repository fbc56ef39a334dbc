#include "file_bytes.hpp"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "wearmap/core/error.hpp"

namespace wearmap::io {
namespace {

// Larger regular files are memory-mapped (a merged map of hundreds of MB: no copy, no second
// resident copy of its bytes), or read into a buffer of their own when they cannot be mapped.
constexpr size_t kReuseMaxBytes = size_t{64} << 20;

struct ThreadBuffer {
  std::vector<char> bytes;
  bool busy = false;
};

ThreadBuffer& thread_buffer() {
  thread_local ThreadBuffer t;
  return t;
}

// Reads the whole of fd into out: size bytes (fstat's, as a memory map would see) for a regular
// file, else (size 0: empty, a pipe or a special file) until EOF.
void read_all(int fd, const std::string& path, size_t size, std::vector<char>& out, size_t& got) {
  got = 0;
  if (out.size() < size + 1) out.resize(size + 1);
  for (;;) {
    if (size > 0 && got == size) return;  // no extra read() for the EOF
    if (got == out.size()) out.resize(out.size() * 2);
    const ssize_t r = ::read(fd, out.data() + got, out.size() - got);  // read(): pipes too
    if (r < 0) {
      if (errno == EINTR) continue;
      throw Error(path, std::string("read failed: ") + std::strerror(errno));
    }
    if (r == 0) return;
    got += static_cast<size_t>(r);
  }
}

struct Fd {
  int fd;
  ~Fd() { ::close(fd); }
};

}  // namespace

FileBytes::FileBytes(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw Error(path, std::string("cannot open: ") + std::strerror(errno));
  const Fd guard{fd};
  struct stat st {};
  if (::fstat(fd, &st) != 0) throw Error(path, std::string("cannot stat: ") + std::strerror(errno));
  if (S_ISDIR(st.st_mode)) throw Error(path, "is a directory, not a file");
  const size_t size = S_ISREG(st.st_mode) && st.st_size > 0 ? static_cast<size_t>(st.st_size) : 0;
  if (size >= kReuseMaxBytes) {
    void* p = ::mmap(nullptr, size, PROT_READ, MAP_PRIVATE, fd, 0);
    if (p != MAP_FAILED) {
      ::madvise(p, size, MADV_SEQUENTIAL);
      map_ = p;
      map_bytes_ = size;
      view_ = std::string_view(static_cast<const char*>(p), size);
      return;
    }
  }
  ThreadBuffer& t = thread_buffer();
  std::vector<char>* buf = nullptr;
  if (!t.busy && size < kReuseMaxBytes) {
    t.busy = true;
    busy_ = &t.busy;
    buf = &t.bytes;
  } else {
    own_ = std::make_unique<std::vector<char>>();
    buf = own_.get();
  }
  size_t got = 0;
  try {
    read_all(fd, path, size, *buf, got);
  } catch (...) {
    if (busy_) *busy_ = false;
    throw;
  }
  view_ = std::string_view(buf->data(), got);
}

FileBytes::~FileBytes() {
  if (busy_) *busy_ = false;
  if (map_) ::munmap(map_, map_bytes_);
}

}  // namespace wearmap::io
