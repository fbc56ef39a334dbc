#include "wearmap/core/atomic_file.hpp"

#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <sstream>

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
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path.string(), std::string("cannot open: ") + std::strerror(errno));
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw Error(path.string(), "read failed");
  return ss.str();
}

}  // namespace wearmap
