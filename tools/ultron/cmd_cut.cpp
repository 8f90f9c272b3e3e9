// ultron cut: a run of segments as a file of its own, by copying bytes.
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <vector>

#include "cli_util.h"
#include "ultron/container.h"

namespace ultron::cli {
namespace {

struct CutOptions {
  std::string input;
  std::string segments;
  std::string output;
};

// Positions in reader.segments() of the segments numbered range.first..range.last.
Result<std::pair<size_t, size_t>> positions(const UltReader& r, const Range& range, const std::string& text) {
  const std::vector<IndexEntry>& s = r.segments();
  if (s.empty()) return invalid_argument("the file has no segment");
  const std::string have =
      " (the file has segments " + std::to_string(s.front().number) + ":" + std::to_string(s.back().number) + ")";
  auto find = [&](uint64_t number) -> std::optional<size_t> {
    for (size_t i = 0; i < s.size(); ++i)
      if (s[i].number == number) return i;
    return std::nullopt;
  };
  const std::optional<size_t> first = find(range.first);
  if (!first) return invalid_argument("no segment " + std::to_string(range.first) + " for --segments " + text + have);
  const std::optional<size_t> last = range.last ? find(*range.last) : s.size() - 1;
  if (!last) return invalid_argument("no segment " + std::to_string(*range.last) + " for --segments " + text + have);
  return std::make_pair(*first, *last);
}

// Where the cut goes. A regular file (or a new one) is written to a
// temporary file beside it, with the old file's mode, and renamed onto it
// once complete: a cut that fails leaves what was there. Anything else (a
// symlink, a device, a fifo) is written in place, as it is named.
struct CutOutput {
  std::string path, temp;
  int fd = -1;

  Status open(const std::string& out) {
    path = out;
    if (out == "-") {
      fd = STDOUT_FILENO;
      return ok_status();
    }
    struct stat st;
    const bool exists = ::lstat(out.c_str(), &st) == 0;
    errno = 0;
    // A directory is a bad command line (exit 2), as for encode's -o.
    struct stat target;  // through a symbolic link too
    if (::stat(out.c_str(), &target) == 0 && S_ISDIR(target.st_mode))
      return invalid_argument(out + ": is a directory; -o names the .ult file to write");
    if (exists && !S_ISREG(st.st_mode)) {
      fd = ::open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
      return fd >= 0 ? ok_status() : io_error("cannot write " + out);
    }
    if (exists && ::access(out.c_str(), W_OK) != 0) return io_error("cannot write " + out);
    mode_t mode = exists ? st.st_mode & 07777 : 0;
    if (!exists) {
      const mode_t mask = ::umask(0);  // read back: umask has no getter
      ::umask(mask);
      mode = 0644 & ~mask;
    }
    std::vector<char> name(out.begin(), out.end());
    const std::string suffix = ".cut-XXXXXX";
    name.insert(name.end(), suffix.begin(), suffix.end());
    name.push_back('\0');
    fd = ::mkstemp(name.data());
    if (fd < 0) return io_error("cannot create " + out);
    temp = name.data();
    if (::fchmod(fd, mode) != 0) {
      Status s = io_error("cannot create " + out);
      abandon();
      return s;
    }
    return ok_status();
  }

  Status commit() {
    if (fd == STDOUT_FILENO) return ok_status();
    errno = 0;
    Status s;
    if (::fsync(fd) != 0 && errno != EINVAL) s = io_error("cannot write " + path);
    if (::close(fd) != 0 && s.ok()) s = io_error("cannot write " + path);
    fd = -1;
    if (s.ok() && !temp.empty() && ::rename(temp.c_str(), path.c_str()) != 0) s = io_error("cannot write " + path);
    if (!s.ok() && !temp.empty()) ::unlink(temp.c_str());
    return s;
  }

  void abandon() {
    if (fd >= 0 && fd != STDOUT_FILENO) ::close(fd);
    fd = -1;
    if (!temp.empty()) ::unlink(temp.c_str());
  }
};

// What was written, counted on the way: the size of the output file is not
// it when the file is /dev/null or a FIFO (QA: "wrote /dev/null: 0 bytes").
struct CountingSink : ByteSink {
  explicit CountingSink(ByteSink& to) : inner(to) {}
  Status write(const uint8_t* data, size_t size) override {
    ULTRON_RETURN_IF_ERROR(inner.write(data, size));
    bytes += size;
    return ok_status();
  }
  Status flush() override { return inner.flush(); }
  ByteSink& inner;
  uint64_t bytes = 0;
};

int run_cut(const CutOptions& o) {
  auto range = parse_range(o.segments);
  if (!range.ok()) return report(range.status().with_context("--segments"));
  if (o.output != "-" && same_file(o.input, o.output)) return report(invalid_argument("-o must not be the input file"));
  auto reader = UltReader::open_file(o.input);
  if (!reader.ok()) return report(about_file(o.input, reader.status()));
  // A damaged chunk (not the torn end of a crashed or growing file) would be
  // left out of the cut without a word: a segment the index lists, metadata.
  for (const ChunkProblem& p : (*reader)->problems())
    if (!p.tail) return report(corrupt(o.input + ": " + p.message + " (ultron verify lists every problem)"));
  auto span = positions(**reader, *range, o.segments);
  if (!span.ok()) return report(span.status().with_context(o.input));
  const auto [first, last] = *span;

  CutOutput out;
  if (Status s = out.open(o.output); !s.ok()) return report(s);
  FdByteSink file(out.fd, o.output == "-" ? "stdout" : o.output);
  CountingSink sink(file);
  Status spliced = splice_segments(**reader, first, last, sink);
  if (spliced.ok()) spliced = sink.flush();
  if (!spliced.ok()) {
    out.abandon();  // a partial cut is worse than none
    return report(spliced.with_context(o.input));
  }
  if (Status s = out.commit(); !s.ok()) return report(s);
  uint64_t frames = 0;
  for (size_t i = first; i <= last; ++i) frames += (*reader)->segments()[i].frame_count;
  if (o.output != "-")
    std::fprintf(stderr, "ultron cut: wrote %s: %llu bytes, segments %llu:%llu (%zu segments, %llu frames)\n",
                 o.output.c_str(), static_cast<unsigned long long>(sink.bytes),
                 static_cast<unsigned long long>((*reader)->segments()[first].number),
                 static_cast<unsigned long long>((*reader)->segments()[last].number), last - first + 1,
                 static_cast<unsigned long long>(frames));
  return 0;
}

}  // namespace

void register_cut(CLI::App& root, int& exit_code) {
  auto o = std::make_shared<CutOptions>();
  CLI::App* c = root.add_subcommand("cut", "Copy a run of segments into a valid .ult of its own (no re-encoding)");
  c->add_option("FILE", o->input, ".ult file")->required()->check(a_path());
  c->add_option("--segments", o->segments, "Segment numbers A:B (inclusive), A: (to the end) or A")->required();
  c->add_option("-o,--output", o->output, "Output .ult, or - for stdout")->required()->check(a_path());
  c->callback([o, &exit_code] { exit_code = run_cut(*o); });
}

}  // namespace ultron::cli
