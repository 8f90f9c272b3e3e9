#include "ultron/frame_source.h"

#include <dirent.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cstdio>

#include "ultron/obj.h"
#include "ultron/ply.h"
#include "frame_pattern.h"

namespace ultron {
namespace {

bool is_directory(const std::string& path) {
  struct stat st;
  return ::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
}

bool file_exists(const std::string& path) {
  struct stat st;
  return ::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}

bool has_mesh_extension(const std::string& name) {
  auto lower = name;
  std::transform(lower.begin(), lower.end(), lower.begin(), ::tolower);
  auto ends = [&](const char* s) {
    size_t n = std::char_traits<char>::length(s);
    return lower.size() > n && lower.compare(lower.size() - n, n, s) == 0;
  };
  return ends(".ply") || ends(".obj");
}

class FileListSource : public FrameSource {
 public:
  FileListSource(std::vector<std::string> files, std::string description, MeshLimits limits)
      : files_(std::move(files)), description_(std::move(description)), limits_(limits) {}
  Result<std::optional<Frame>> next() override {
    if (next_ >= files_.size()) return std::optional<Frame>();
    // Not opened unless a file: opening a FIFO would wait for a writer.
    struct stat st;
    if (::stat(files_[next_].c_str(), &st) == 0 && !S_ISREG(st.st_mode))
      return Status(ErrorCode::kIoError, files_[next_] + ": not a regular file");
    ULTRON_ASSIGN_OR_RETURN(Frame f, read_mesh_file(files_[next_++], limits_));
    return std::optional<Frame>(std::move(f));
  }
  std::string describe() const override { return description_; }
  std::optional<size_t> size_hint() const override { return files_.size(); }

 private:
  std::vector<std::string> files_;
  std::string description_;
  MeshLimits limits_;
  size_t next_ = 0;
};

class PlyStreamSource : public FrameSource {
 public:
  PlyStreamSource(std::unique_ptr<ByteSource> bytes, MeshLimits limits)
      : bytes_(std::move(bytes)), reader_(*bytes_, limits) {}
  // An error names the frame it stopped in ("stdin frame 7: byte 81234:
  // stream ended inside vertex data"): what a user of a live producer needs.
  Result<std::optional<Frame>> next() override {
    auto frame = reader_.next();
    if (frame.ok() || frame.status().code() == ErrorCode::kCancelled) return frame;
    // A source that failed before its first byte (a producer that cannot be
    // reached) has no frame to name.
    if (frame.status().code() == ErrorCode::kIoError && reader_.bytes_consumed() == 0) return frame.status();
    const std::string name = bytes_->name();
    std::string message = frame.status().message();
    if (message.compare(0, name.size() + 2, name + ": ") == 0) message.erase(0, name.size() + 2);
    return Status(frame.status().code(), name + " frame " + std::to_string(reader_.frames_read()) + ": " + message);
  }
  std::string describe() const override { return "PLY stream on " + bytes_->name(); }

 private:
  std::unique_ptr<ByteSource> bytes_;
  PlyStreamReader reader_;
};

// Expands a printf pattern with one integer conversion, from index 0 (or 1,
// when 0 is absent) until the first missing file.
Result<std::vector<std::string>> expand_pattern(const std::string& pattern) {
  ULTRON_RETURN_IF_ERROR(find_frame_conversion(pattern, "a frame pattern").status());
  auto name_of = [&](long i) {
    char buf[4096];
    std::snprintf(buf, sizeof buf, pattern.c_str(), i);
    return std::string(buf);
  };
  std::vector<std::string> files;
  long first = file_exists(name_of(0)) ? 0 : 1;
  for (long i = first;; ++i) {
    std::string name = name_of(i);
    if (!file_exists(name)) break;
    files.push_back(name);
  }
  // Inputs that are not there are I/O errors (exit 1), as decode's are.
  if (files.empty())
    return Status(ErrorCode::kIoError, pattern + ": no file matches the pattern (tried " + name_of(0) + ")");
  return files;
}

}  // namespace

bool natural_less(const std::string& a, const std::string& b) {
  size_t i = 0, j = 0;
  while (i < a.size() && j < b.size()) {
    if (std::isdigit(static_cast<unsigned char>(a[i])) && std::isdigit(static_cast<unsigned char>(b[j]))) {
      size_t i2 = i, j2 = j;
      while (i2 < a.size() && a[i2] == '0') ++i2;
      while (j2 < b.size() && b[j2] == '0') ++j2;
      size_t ie = i2, je = j2;
      while (ie < a.size() && std::isdigit(static_cast<unsigned char>(a[ie]))) ++ie;
      while (je < b.size() && std::isdigit(static_cast<unsigned char>(b[je]))) ++je;
      if (ie - i2 != je - j2) return ie - i2 < je - j2;
      int c = a.compare(i2, ie - i2, b, j2, je - j2);
      if (c != 0) return c < 0;
      if (ie - i != je - j) return ie - i < je - j;  // fewer leading zeros first
      i = ie;
      j = je;
      continue;
    }
    if (a[i] != b[j]) return a[i] < b[j];
    ++i;
    ++j;
  }
  return a.size() - i < b.size() - j;
}

Result<std::vector<std::string>> list_mesh_files(const std::string& directory) {
  DIR* dir = ::opendir(directory.c_str());
  if (!dir) return io_error(directory + ": cannot open directory");
  std::vector<std::string> names;
  while (struct dirent* e = ::readdir(dir)) {
    std::string name = e->d_name;
    if (name.empty() || name[0] == '.') continue;
    if (has_mesh_extension(name)) names.push_back(name);
  }
  ::closedir(dir);
  std::sort(names.begin(), names.end(), natural_less);
  std::vector<std::string> paths;
  const std::string prefix = !directory.empty() && directory.back() == '/' ? directory : directory + "/";
  // A directory named x.ply is not a frame, and reading it stopped the
  // encode midway (QA); anything else named so (a dangling link, a FIFO)
  // is kept, to fail on reading rather than leave a frame out unsaid.
  for (const auto& n : names)
    if (!is_directory(prefix + n)) paths.push_back(prefix + n);
  return paths;
}

std::unique_ptr<FrameSource> make_ply_stream_source(std::unique_ptr<ByteSource> bytes, MeshLimits limits) {
  return std::make_unique<PlyStreamSource>(std::move(bytes), limits);
}

Result<std::vector<std::string>> frame_files(const std::vector<std::string>& inputs) {
  if (inputs.empty()) return invalid_argument("no input given");
  auto is_pattern = [](const std::string& in) { return in.find('%') != std::string::npos && !file_exists(in); };
  if (inputs.size() == 1) {
    const std::string& in = inputs[0];
    if (in == "-") return std::vector<std::string>();
    if (is_directory(in)) {
      ULTRON_ASSIGN_OR_RETURN(std::vector<std::string> files, list_mesh_files(in));
      if (files.empty()) return Status(ErrorCode::kIoError, in + ": no .ply or .obj files in the directory");
      return files;
    }
    if (is_pattern(in)) return expand_pattern(in);
  }
  for (const auto& f : inputs) {
    // Several inputs are frame files, one per frame (QA: a directory among
    // them was said to be no such file).
    const char* kind = f == "-" ? "(stdin)" : is_directory(f) ? "a directory" : nullptr;
    if (!kind && is_pattern(f)) kind = "a pattern";
    if (kind)
      return invalid_argument(f + (f == "-" ? " " : ": ") + kind + " must be the only input (several inputs are frame files, one a frame)");
    struct stat st;
    if (::stat(f.c_str(), &st) != 0) return Status(ErrorCode::kIoError, f + ": no such file");
    if (!S_ISREG(st.st_mode)) return invalid_argument(f + ": not a regular file");
  }
  return inputs;
}

Result<std::unique_ptr<FrameSource>> open_frame_source(const std::vector<std::string>& inputs, MeshLimits limits) {
  ULTRON_ASSIGN_OR_RETURN(std::vector<std::string> files, frame_files(inputs));
  if (inputs.size() == 1 && inputs[0] == "-") {
    return std::unique_ptr<FrameSource>(
        make_ply_stream_source(std::make_unique<FdByteSource>(STDIN_FILENO, "stdin"), limits));
  }
  const std::string description = inputs.size() == 1 ? inputs[0] : std::to_string(inputs.size()) + " files";
  return std::unique_ptr<FrameSource>(std::make_unique<FileListSource>(std::move(files), description, limits));
}

}  // namespace ultron
