#include "ultron/frame_sink.h"

#include "frame_pattern.h"

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cctype>
#include <cstdio>
#include <filesystem>

#include "ultron/obj.h"
#include "ultron/ply.h"

namespace ultron {
namespace {

// The directory and any parents it lacks, as mkdir -p.
Status make_directories(const std::string& dir) {
  std::error_code error;
  std::filesystem::create_directories(dir, error);
  if (error) return Status(ErrorCode::kIoError, dir + ": cannot create directory (" + error.message() + ")");
  return ok_status();
}

Status write_all(int fd, const uint8_t* data, size_t size, const std::string& name) {
  size_t done = 0;
  while (done < size) {
    ssize_t n = ::write(fd, data + done, size - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      return io_error(name + ": write failed");
    }
    done += static_cast<size_t>(n);
  }
  return ok_status();
}

// ".ply" or ".obj" in any case when the name ends in one, else "".
std::string frame_extension(const std::string& name) {
  if (name.size() < 4) return "";
  std::string ext = name.substr(name.size() - 4);
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext == ".ply" || ext == ".obj" ? ext : "";
}

class PatternSink : public FrameSink {
 public:
  PatternSink(std::string pattern, FrameSinkOptions options) : pattern_(std::move(pattern)), options_(options) {}
  Status write(uint64_t index, const Mesh& mesh, std::optional<double> time) override {
    char name[4096];
    std::snprintf(name, sizeof name, pattern_.c_str(), static_cast<unsigned long long>(index));
    std::string path = name;
    if (frame_extension(path) == ".obj") return write_obj_file(path, mesh);
    PlyWriteOptions o;
    o.format = options_.ascii ? PlyFormat::kAscii : PlyFormat::kBinaryLittleEndian;
    o.time_seconds = time;
    return write_ply_file(path, mesh, o);
  }
  std::string describe() const override { return pattern_; }

 private:
  std::string pattern_;
  FrameSinkOptions options_;
};

class PlyStreamSink : public FrameSink {
 public:
  PlyStreamSink(int fd, std::string name, FrameSinkOptions options) : fd_(fd), name_(std::move(name)), options_(options) {}
  Status write(uint64_t, const Mesh& mesh, std::optional<double> time) override {
    PlyWriteOptions o;
    o.format = options_.ascii ? PlyFormat::kAscii : PlyFormat::kBinaryLittleEndian;
    o.time_seconds = time;
    std::vector<uint8_t> bytes = write_ply(mesh, o);
    return write_all(fd_, bytes.data(), bytes.size(), name_);
  }
  std::string describe() const override { return name_; }

 private:
  int fd_;
  std::string name_;
  FrameSinkOptions options_;
};

// "%llu" so the pattern can be fed a 64-bit frame index (unsigned: a forged
// file numbers frames up to 2^64 - 1, QA saw frame_-0030.ply): rewrite the one
// integer conversion of a user pattern (%05d) into its unsigned long long form.
Result<std::string> widen_pattern(const std::string& pattern) {
  ULTRON_ASSIGN_OR_RETURN(const FrameConversion c, find_frame_conversion(pattern, "an output pattern"));
  return pattern.substr(0, c.conversion) + "llu" + pattern.substr(c.conversion + 1);
}

}  // namespace

std::unique_ptr<FrameSink> make_ply_stream_sink(int fd, std::string name, FrameSinkOptions options) {
  return std::make_unique<PlyStreamSink>(fd, std::move(name), options);
}

Result<std::unique_ptr<FrameSink>> open_frame_sink(const std::string& spec, FrameSinkOptions options) {
  if (spec == "-") return make_ply_stream_sink(STDOUT_FILENO, "stdout", options);
  struct stat st;
  if (spec.find('%') != std::string::npos) {
    ULTRON_ASSIGN_OR_RETURN(std::string pattern, widen_pattern(spec));
    // The extension says the format: anything else would be PLY bytes in a
    // file that claims to be something else.
    if (frame_extension(spec).empty())
      return invalid_argument(spec + ": an output pattern ends in .ply or .obj (the format of its files)");
    // Its directory is made as a directory output's is.
    const size_t slash = spec.find_last_of('/');
    if (slash != std::string::npos && slash > 0) {
      const std::string dir = spec.substr(0, slash);
      if (dir.find('%') != std::string::npos)
        return invalid_argument(spec + ": the frame number goes in the file name, not a directory");
      ULTRON_RETURN_IF_ERROR(make_directories(dir));
    }
    return std::unique_ptr<FrameSink>(std::make_unique<PatternSink>(pattern, options));
  }
  if (::stat(spec.c_str(), &st) != 0) {
    // A directory named like a file would surprise whoever asked for the file.
    if (!frame_extension(spec).empty())
      return invalid_argument(spec + ": frames go to a directory or a pattern with %d (e.g. " +
                              spec.substr(0, spec.size() - 4) + "_%05d" + spec.substr(spec.size() - 4) + "), not one file");
    ULTRON_RETURN_IF_ERROR(make_directories(spec));
  } else if (!S_ISDIR(st.st_mode)) {
    return invalid_argument(spec + ": exists and is not a directory");
  }
  return std::unique_ptr<FrameSink>(std::make_unique<PatternSink>(spec + "/frame_%05llu.ply", options));
}

}  // namespace ultron
