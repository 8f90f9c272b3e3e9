#include "random_access.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace ultron::ult {

Result<std::vector<uint8_t>> RandomAccess::read_bytes(uint64_t offset, size_t n) const {
  std::vector<uint8_t> out(n);
  ULTRON_RETURN_IF_ERROR(read(offset, n, out.data()));
  return out;
}

namespace {

class FileAccess : public RandomAccess {
 public:
  FileAccess(int fd, std::string name) : fd_(fd) { name_ = std::move(name); }
  ~FileAccess() override { ::close(fd_); }
  FileAccess(const FileAccess&) = delete;
  FileAccess& operator=(const FileAccess&) = delete;

  Status read(uint64_t offset, size_t n, uint8_t* dst) const override {
    if (offset > size_ || n > size_ - offset)
      return truncated(name_ + ": bytes " + std::to_string(offset) + "+" + std::to_string(n) + " lie past its end");
    while (n > 0) {
      errno = 0;
      const ssize_t got = ::pread(fd_, dst, n, static_cast<off_t>(offset));
      if (got < 0 && errno == EINTR) continue;
      if (got < 0) return io_error("cannot read " + name_);
      // The file shrank under us (rewritten, truncated): as good as truncated.
      if (got == 0) return truncated(name_ + ": ends before byte " + std::to_string(offset + n) + " (it shrank)");
      dst += got;
      offset += static_cast<uint64_t>(got);
      n -= static_cast<size_t>(got);
    }
    return ok_status();
  }

  Status refresh() override {
    struct stat st;
    errno = 0;
    if (::fstat(fd_, &st) != 0) return io_error("cannot stat " + name_);
    if (!S_ISREG(st.st_mode)) return invalid_argument(name_ + " is not a regular file");
    size_ = static_cast<uint64_t>(st.st_size);
    return ok_status();
  }

 private:
  int fd_;
};

class MemoryAccess : public RandomAccess {
 public:
  explicit MemoryAccess(std::vector<uint8_t> bytes) : bytes_(std::move(bytes)) {
    name_ = "buffer";
    size_ = bytes_.size();
  }
  Status read(uint64_t offset, size_t n, uint8_t* dst) const override {
    if (offset > size_ || n > size_ - offset)
      return truncated(name_ + ": bytes " + std::to_string(offset) + "+" + std::to_string(n) + " lie past its end");
    if (n > 0) std::memcpy(dst, bytes_.data() + offset, n);
    return ok_status();
  }
  Status refresh() override { return ok_status(); }

 private:
  std::vector<uint8_t> bytes_;
};

}  // namespace

Result<std::unique_ptr<RandomAccess>> open_file_access(const std::string& path) {
  // Without blocking: open() of a FIFO waits for a writer (QA: info,
  // verify, cut and extract-key of one hung); refresh() then refuses it.
  errno = 0;
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
  if (fd < 0) return io_error("cannot open " + path);
  const int flags = ::fcntl(fd, F_GETFL);
  if (flags >= 0) ::fcntl(fd, F_SETFL, flags & ~O_NONBLOCK);
  auto access = std::make_unique<FileAccess>(fd, path);
  ULTRON_RETURN_IF_ERROR(access->refresh());
  return std::unique_ptr<RandomAccess>(std::move(access));
}

std::unique_ptr<RandomAccess> memory_access(std::vector<uint8_t> bytes) {
  return std::make_unique<MemoryAccess>(std::move(bytes));
}

}  // namespace ultron::ult
