#include "catalogue.h"

#include <dirent.h>
#include <sys/stat.h>

#include <cerrno>
#include <climits>
#include <cstdlib>

#include "request_target.h"

namespace ultron::server {
namespace {

FileStat to_file_stat(const struct stat& st) {
  FileStat f;
  f.dev = static_cast<uint64_t>(st.st_dev);
  f.ino = static_cast<uint64_t>(st.st_ino);
  f.size = static_cast<uint64_t>(st.st_size);
  f.mtime_ns = static_cast<int64_t>(st.st_mtim.tv_sec) * 1000000000 + st.st_mtim.tv_nsec;
  return f;
}

Result<std::string> real_path(const std::string& path) {
  errno = 0;
  char* r = ::realpath(path.c_str(), nullptr);
  if (!r) return io_error("cannot resolve " + path);
  std::string out(r);
  std::free(r);
  return out;
}

struct Walk {
  std::string root;  // resolved
  const CatalogueLimits& limits;
  std::vector<CatalogueEntry> out;

  bool inside_root(const std::string& path) const {
    return path.size() > root.size() + 1 && path.compare(0, root.size(), root) == 0 && path[root.size()] == '/';
  }

  void add(std::string name, std::string path, const struct stat& st) {
    if (out.size() >= limits.max_files || !is_valid_name(name)) return;
    out.push_back(CatalogueEntry{std::move(name), std::move(path), to_file_stat(st)});
  }

  void dir(const std::string& rel, int depth) {
    const std::string abs = rel.empty() ? root : root + "/" + rel;
    DIR* d = ::opendir(abs.c_str());
    if (!d) return;
    while (const dirent* e = ::readdir(d)) {
      const std::string leaf = e->d_name;
      if (leaf.empty() || leaf.front() == '.') continue;  // ".", "..", hidden
      const std::string name = rel.empty() ? leaf : rel + "/" + leaf;
      const std::string path = root + "/" + name;
      struct stat st;
      if (::lstat(path.c_str(), &st) != 0) continue;
      if (S_ISDIR(st.st_mode)) {
        if (depth < limits.max_depth) dir(name, depth + 1);
      } else if (S_ISREG(st.st_mode)) {
        add(name, path, st);
      } else if (S_ISLNK(st.st_mode)) {
        Result<std::string> target = real_path(path);
        struct stat tst;
        if (target.ok() && inside_root(*target) && ::stat(target->c_str(), &tst) == 0 && S_ISREG(tst.st_mode))
          add(name, *target, tst);
      }
    }
    ::closedir(d);
  }
};

}  // namespace

Result<std::vector<CatalogueEntry>> scan_catalogue(const std::string& root, const CatalogueLimits& limits) {
  ULTRON_ASSIGN_OR_RETURN(std::string resolved, real_path(root));
  struct stat st;
  if (::stat(resolved.c_str(), &st) != 0 || !S_ISDIR(st.st_mode))
    return invalid_argument(root + " is not a directory");
  Walk walk{resolved == "/" ? std::string() : resolved, limits, {}};
  walk.dir("", 0);
  return std::move(walk.out);
}

void Catalogue::update(std::vector<CatalogueEntry> scan) {
  std::map<std::string, std::shared_ptr<ServedFile>> next;
  for (CatalogueEntry& e : scan) {
    auto old = files_.find(e.name);
    if (old != files_.end() && old->second->is(e)) {
      next.emplace(e.name, old->second);
    } else {
      std::string name = e.name;
      next.emplace(std::move(name), std::make_shared<ServedFile>(std::move(e)));
    }
  }
  files_.swap(next);
}

std::shared_ptr<ServedFile> Catalogue::find(const std::string& name) const {
  auto it = files_.find(name);
  return it == files_.end() ? nullptr : it->second;
}

std::vector<std::string> Catalogue::names() const {
  std::vector<std::string> out;
  for (const auto& [name, file] : files_) out.push_back(name);
  return out;
}

}  // namespace ultron::server
