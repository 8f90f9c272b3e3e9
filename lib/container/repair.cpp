// `verify --repair`: completes a file whose writer never closed it. Only
// appending is needed when every problem lies in the tail; anything earlier
// would need a rewrite, and repair refuses rather than lose data silently.
#include <fcntl.h>
#include <unistd.h>

#include <cerrno>

#include "format.h"

namespace ultron {

Result<RepairOutcome> repair_file(const std::string& path, ContainerLimits limits) {
  ULTRON_ASSIGN_OR_RETURN(std::unique_ptr<UltReader> reader, UltReader::open_file(path, limits, OpenMode::kVerify));
  RepairOutcome outcome;
  outcome.segments = reader->segments().size();
  outcome.frames = reader->total_frames();
  outcome.kept_bytes = reader->size();
  if (reader->has_footer() && reader->problems().empty()) return outcome;
  const uint64_t keep = reader->data_end();
  // Cutting there would drop every later stream (QA: `cat a.ult b.ult`
  // repaired to a.ult's frames alone, exit 0).
  if (const std::optional<uint64_t> at = reader->another_stream_at())
    return unsupported("cannot repair " + path + ": another stream begins at byte " + std::to_string(*at) +
                       " (concatenated files), which repair would cut off; split the file there first (head -c " +
                       std::to_string(*at) + ", tail -c +" + std::to_string(*at + 1) + ")");
  for (const ChunkProblem& p : reader->problems()) {
    if (p.offset < keep)
      return corrupt("cannot repair " + path + ": " + p.message + " (before the end of the data at byte " +
                     std::to_string(keep) + ", which appending an index cannot fix)");
  }
  std::vector<uint8_t> tail;
  ult::append_index_and_footer(tail, reader->segments(), keep);
  const uint64_t size = reader->size();
  reader.reset();

  errno = 0;
  const int fd = ::open(path.c_str(), O_WRONLY | O_CLOEXEC);
  if (fd < 0) return io_error("cannot open " + path + " for repair");
  Status st;
  if (::ftruncate(fd, static_cast<off_t>(keep)) != 0) st = io_error("cannot truncate " + path);
  for (size_t done = 0; st.ok() && done < tail.size();) {
    const ssize_t n = ::pwrite(fd, tail.data() + done, tail.size() - done, static_cast<off_t>(keep + done));
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0)
      st = io_error("cannot write " + path);
    else
      done += static_cast<size_t>(n);
  }
  if (st.ok() && ::fsync(fd) != 0) st = io_error("cannot sync " + path);
  ::close(fd);
  ULTRON_RETURN_IF_ERROR(st);

  // Trust, but check: the result must read as a complete, valid file.
  ULTRON_ASSIGN_OR_RETURN(reader, UltReader::open_file(path, limits, OpenMode::kVerify));
  if (!reader->has_footer() || !reader->problems().empty() || reader->segments().size() != outcome.segments)
    return corrupt("repair of " + path + " did not produce a valid file" +
                   (reader->problems().empty() ? std::string() : ": " + reader->problems().front().message));
  outcome.changed = true;
  outcome.kept_bytes = keep;
  outcome.dropped_bytes = size - keep;
  return outcome;
}

}  // namespace ultron
