// One file of the catalogue as the server uses it: a descriptor shared by
// every response (opened once, O_NOFOLLOW, checked to be the inode the scan
// saw), its current size and time, and its container view (segments, footer)
// refreshed when the file has grown. Everything here runs on the loop
// thread; the reads are small (chunk headers, footer, index) and hit the
// page cache, while the bulk bytes of responses go through uv_fs_read.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "ultron/container.h"
#include "ultron/status.h"

namespace ultron::server {

struct FileStat {
  uint64_t dev = 0, ino = 0, size = 0;
  int64_t mtime_ns = 0;
};

struct CatalogueEntry {
  std::string name;  // as requested: "dir/x.ult"
  std::string path;  // where it is (inside the root)
  FileStat stat;     // as the scan saw it
};

class ServedFile {
 public:
  explicit ServedFile(CatalogueEntry entry) : entry_(std::move(entry)) {}
  ~ServedFile();
  ServedFile(const ServedFile&) = delete;
  ServedFile& operator=(const ServedFile&) = delete;

  const std::string& name() const { return entry_.name; }
  bool is(const CatalogueEntry& e) const { return e.stat.dev == entry_.stat.dev && e.stat.ino == entry_.stat.ino; }

  // Opens the file the first time; then its current size and time (fstat).
  Result<FileStat> stat();
  int fd() const { return fd_; }

  // The container view (opened once through the descriptor, refreshed when
  // the size changed since). Fails for a file that is not a .ult.
  Result<const UltReader*> container();
  // Appended to by a writer that has not closed it yet: no footer, and
  // modified less than `live_timeout_s` ago (an old file without footer is a
  // crashed one, served as it is).
  bool is_live(double live_timeout_s);

 private:
  CatalogueEntry entry_;
  int fd_ = -1;
  std::unique_ptr<UltReader> reader_;
  FileStat last_;  // of the last stat()
};

// HTTP validators of a file state.
std::string etag_of(const FileStat& s);
int64_t seconds_of(const FileStat& s);

}  // namespace ultron::server
