// The catalogue: every .ult under the root, by name, built at start and
// refreshed on a timer. A request name is only ever looked up here. Symlinks
// are followed only to regular files inside the root, and a file is opened
// with O_NOFOLLOW and must still be the inode the scan saw (no swap between
// the scan and the open).
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "served_file.h"
#include "ultron/status.h"

namespace ultron::server {

struct CatalogueLimits {
  size_t max_files = 100000;
  int max_depth = 16;
};

// Walks `root` (resolved with realpath). Regular files whose name relative to
// the root passes is_valid_name; symlinks whose realpath is a regular file
// inside the root (the entry's path is then that target); symlinked
// directories are not entered (no cycles, no escape). Unreadable directories
// are skipped; only an unusable root is an error.
Result<std::vector<CatalogueEntry>> scan_catalogue(const std::string& root, const CatalogueLimits& limits = {});

class Catalogue {
 public:
  // Replaces the listing with a new scan. A file that is still the same inode
  // keeps its ServedFile (its open descriptor, its container view and its
  // live readers); a name now naming another inode gets a new one. Responses
  // in progress hold their ServedFile and finish on the old inode.
  void update(std::vector<CatalogueEntry> scan);
  std::shared_ptr<ServedFile> find(const std::string& name) const;
  size_t size() const { return files_.size(); }
  std::vector<std::string> names() const;

 private:
  std::map<std::string, std::shared_ptr<ServedFile>> files_;
};

}  // namespace ultron::server
