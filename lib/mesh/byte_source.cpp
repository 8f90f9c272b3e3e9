#include "ultron/byte_source.h"

#include <fcntl.h>
#include <poll.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "ultron/stop_signal.h"

namespace ultron {

FdByteSource::~FdByteSource() {
  if (owns_ && fd_ >= 0) ::close(fd_);
}

Result<size_t> FdByteSource::read(uint8_t* dst, size_t capacity) {
  for (;;) {
    if (stop_) {
      // Wait for bytes or the stop request, whichever comes first: a plain
      // read() would sit out a signal (it is restarted after EINTR).
      if (stop_->requested()) return StopSignal::cancelled(name_);
      pollfd p[2] = {{fd_, POLLIN, 0}, {stop_->fd(), POLLIN, 0}};
      if (::poll(p, 2, -1) < 0) {
        if (errno == EINTR) continue;
        return io_error(name_ + ": poll failed");
      }
      if (stop_->requested()) return StopSignal::cancelled(name_);
    }
    ssize_t n = ::read(fd_, dst, capacity);
    if (n >= 0) return static_cast<size_t>(n);
    if (errno == EINTR) continue;
    return io_error(name_ + ": read failed");
  }
}

Result<std::unique_ptr<FdByteSource>> open_file_source(const std::string& path) {
  errno = 0;
  int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return io_error(path + ": cannot open");
  return std::make_unique<FdByteSource>(fd, path, true);
}

Result<size_t> MemoryByteSource::read(uint8_t* dst, size_t capacity) {
  size_t n = std::min({capacity, size_ - pos_, max_chunk_});
  if (n > 0) std::memcpy(dst, data_ + pos_, n);
  pos_ += n;
  return n;
}

Result<std::vector<uint8_t>> read_file_bytes(const std::string& path, uint64_t max_bytes) {
  errno = 0;
  int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return io_error(path + ": cannot open");
  struct stat st;
  if (::fstat(fd, &st) != 0) {
    ::close(fd);
    return io_error(path + ": cannot stat");
  }
  if (S_ISDIR(st.st_mode)) {
    ::close(fd);
    return invalid_argument(path + ": is a directory");
  }
  if (static_cast<uint64_t>(st.st_size) > max_bytes) {
    ::close(fd);
    return limit_exceeded(path + ": " + std::to_string(st.st_size) + " bytes exceeds the limit of " +
                          std::to_string(max_bytes));
  }
  std::vector<uint8_t> data;
  data.reserve(static_cast<size_t>(st.st_size));
  uint8_t chunk[1 << 16];
  for (;;) {
    ssize_t n = ::read(fd, chunk, sizeof chunk);
    if (n < 0) {
      if (errno == EINTR) continue;
      Status s = io_error(path + ": read failed");
      ::close(fd);
      return s;
    }
    if (n == 0) break;
    if (data.size() + static_cast<size_t>(n) > max_bytes) {
      ::close(fd);
      return limit_exceeded(path + ": larger than the limit of " + std::to_string(max_bytes) + " bytes");
    }
    data.insert(data.end(), chunk, chunk + n);
  }
  ::close(fd);
  return data;
}

Status write_file_bytes(const std::string& path, const uint8_t* data, size_t size) {
  errno = 0;
  int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return io_error(path + ": cannot create");
  size_t done = 0;
  while (done < size) {
    ssize_t n = ::write(fd, data + done, size - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      Status s = io_error(path + ": write failed");
      ::close(fd);
      return s;
    }
    done += static_cast<size_t>(n);
  }
  if (::close(fd) != 0) return io_error(path + ": close failed");
  return ok_status();
}

}  // namespace ultron
