#include "served_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <ctime>

namespace ultron::server {

ServedFile::~ServedFile() {
  reader_.reset();
  if (fd_ >= 0) ::close(fd_);
}

Result<FileStat> ServedFile::stat() {
  if (fd_ < 0) {
    errno = 0;
    const int fd = ::open(entry_.path.c_str(), O_RDONLY | O_CLOEXEC | O_NOFOLLOW | O_NONBLOCK);
    if (fd < 0) return io_error("cannot open " + entry_.name);
    struct stat st;
    if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode) || static_cast<uint64_t>(st.st_dev) != entry_.stat.dev ||
        static_cast<uint64_t>(st.st_ino) != entry_.stat.ino) {
      ::close(fd);
      return io_error(entry_.name + " changed since the catalogue was built");
    }
    fd_ = fd;
  }
  struct stat st;
  errno = 0;
  if (::fstat(fd_, &st) != 0) return io_error("cannot stat " + entry_.name);
  last_ = entry_.stat;
  last_.size = static_cast<uint64_t>(st.st_size);
  last_.mtime_ns = static_cast<int64_t>(st.st_mtim.tv_sec) * 1000000000 + st.st_mtim.tv_nsec;
  return last_;
}

Result<const UltReader*> ServedFile::container() {
  ULTRON_ASSIGN_OR_RETURN(const FileStat now, stat());
  if (!reader_) {
    // Through our descriptor, so the reader sees the inode we checked.
    ULTRON_ASSIGN_OR_RETURN(reader_, UltReader::open_file("/proc/self/fd/" + std::to_string(fd_)));
  } else if (reader_->size() != now.size) {
    ULTRON_RETURN_IF_ERROR(reader_->refresh());
  }
  return reader_.get();
}

bool ServedFile::is_live(double live_timeout_s) {
  Result<const UltReader*> c = container();
  if (!c.ok() || (*c)->has_footer()) return false;
  struct timespec now;
  ::clock_gettime(CLOCK_REALTIME, &now);
  const double age = static_cast<double>(now.tv_sec) + now.tv_nsec * 1e-9 - last_.mtime_ns * 1e-9;
  return age < live_timeout_s;
}

std::string etag_of(const FileStat& s) {
  char buf[80];
  std::snprintf(buf, sizeof buf, "\"%llx-%llx-%llx\"", static_cast<unsigned long long>(s.ino),
                static_cast<unsigned long long>(s.size), static_cast<unsigned long long>(s.mtime_ns));
  return buf;
}

int64_t seconds_of(const FileStat& s) { return s.mtime_ns / 1000000000; }

}  // namespace ultron::server
