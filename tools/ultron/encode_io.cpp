#include "encode_io.h"

#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>

#include "cli_util.h"
#include "ultron/net.h"

namespace ultron::cli {

Result<EncodeInput> open_encode_input(const std::vector<std::string>& inputs, StopSignal& stop) {
  EncodeInput in;
  if (inputs.size() == 1 && inputs[0] == "-") {
    in.live = in.open_output_at_once = true;
    in.frames = make_ply_stream_source(std::make_unique<FdByteSource>(STDIN_FILENO, "stdin", false, &stop));
    return in;
  }
  if (inputs.size() == 1 && is_tcp_url(inputs[0])) {
    ULTRON_ASSIGN_OR_RETURN(TcpEndpoint endpoint, parse_tcp_url(inputs[0]));
    TcpSourceOptions options;
    options.stop = &stop;
    ULTRON_ASSIGN_OR_RETURN(std::unique_ptr<TcpByteSource> tcp, TcpByteSource::open(endpoint, options));
    // With port 0 this is the only way to learn the port: always said.
    if (endpoint.mode == TcpEndpoint::Mode::kListen)
      std::fprintf(stderr, "ultron encode: listening on %s\n", tcp->name().c_str());
    in.live = true;
    in.open_output_at_once = endpoint.mode == TcpEndpoint::Mode::kListen;
    in.frames = make_ply_stream_source(std::move(tcp));
    return in;
  }
  ULTRON_ASSIGN_OR_RETURN(in.frames, open_frame_source(inputs));
  return in;
}

Result<std::unique_ptr<EncodeOutput>> EncodeOutput::open_spec(const std::string& spec) {
  if (spec != "-" && !is_tcp_url(spec)) return open_file(spec);
  auto out = std::unique_ptr<EncodeOutput>(new EncodeOutput());
  if (spec == "-") {
    if (isatty(STDOUT_FILENO)) return invalid_argument("refusing to write a .ult to a terminal; use -o FILE");
    out->sink_ = std::make_unique<FdByteSink>(STDOUT_FILENO, "stdout");
    return out;
  }
  ULTRON_ASSIGN_OR_RETURN(TcpEndpoint endpoint, parse_tcp_url(spec));
  ULTRON_ASSIGN_OR_RETURN(out->sink_, connect_tcp_sink(endpoint));
  return out;
}

Result<std::unique_ptr<EncodeOutput>> EncodeOutput::open_file(const std::string& path) {
  // What creating it later would refuse, said now, before any frame is read.
  struct stat st;
  if (::stat(path.c_str(), &st) == 0) {
    if (S_ISDIR(st.st_mode)) return invalid_argument(path + ": is a directory, not a file");
    if (::access(path.c_str(), W_OK) != 0) return io_error("cannot write " + path);
  } else {
    const size_t slash = path.find_last_of('/');
    const std::string dir = slash == std::string::npos ? "." : slash == 0 ? "/" : path.substr(0, slash);
    if (::access(dir.c_str(), W_OK | X_OK) != 0) return io_error("cannot create " + path);
  }
  auto out = std::unique_ptr<EncodeOutput>(new EncodeOutput());
  out->path_ = path;
  return out;
}

Result<std::unique_ptr<EncodeOutput>> EncodeOutput::open_log(const std::string& spec) {
  if (spec != "-") return open_file(spec);
  auto out = std::unique_ptr<EncodeOutput>(new EncodeOutput());
  out->sink_ = std::make_unique<FdByteSink>(STDOUT_FILENO, "stdout");
  return out;
}

Status EncodeOutput::open() {
  if (sink_) return ok_status();
  ULTRON_ASSIGN_OR_RETURN(std::unique_ptr<FdByteSink> file, create_file_sink(path_));
  sink_ = std::move(file);
  std::vector<uint8_t> waiting;
  waiting.swap(waiting_);
  if (waiting.empty()) return ok_status();
  Status s = sink_->write(waiting.data(), waiting.size());
  if (!s.ok() && write_failure_.ok()) write_failure_ = s;
  return s;
}

Status EncodeOutput::write(const uint8_t* data, size_t size) {
  if (sink_) {
    Status s = sink_->write(data, size);
    if (!s.ok() && write_failure_.ok()) write_failure_ = s;
    return s;
  }
  waiting_.insert(waiting_.end(), data, data + size);
  return ok_status();
}

Status EncodeOutput::flush() { return sink_ ? sink_->flush() : ok_status(); }

Status check_output_is_not_input(const std::string& output, const std::vector<std::string>& inputs,
                                 const std::string& option) {
  if (output == "-" || is_tcp_url(output)) return ok_status();
  if (inputs.size() == 1 && (inputs[0] == "-" || is_tcp_url(inputs[0]))) return ok_status();
  if (::access(output.c_str(), F_OK) != 0) return ok_status();
  ULTRON_ASSIGN_OR_RETURN(const std::vector<std::string> files, frame_files(inputs));
  for (const std::string& f : files)
    if (same_file(f, output)) return invalid_argument(option + " " + output + " is one of the input frames (" + f + ")");
  return ok_status();
}

}  // namespace ultron::cli
