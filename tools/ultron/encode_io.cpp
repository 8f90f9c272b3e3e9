#include "encode_io.h"

#include <unistd.h>

#include <cstdio>

#include "ultron/net.h"

namespace ultron::cli {

Result<EncodeInput> open_encode_input(const std::vector<std::string>& inputs, StopSignal& stop) {
  EncodeInput in;
  if (inputs.size() == 1 && inputs[0] == "-") {
    in.live = true;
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
    in.frames = make_ply_stream_source(std::move(tcp));
    return in;
  }
  ULTRON_ASSIGN_OR_RETURN(in.frames, open_frame_source(inputs));
  return in;
}

Result<std::unique_ptr<ByteSink>> open_encode_output(const std::string& spec) {
  if (spec == "-") {
    if (isatty(STDOUT_FILENO)) return invalid_argument("refusing to write a .ult to a terminal; use -o FILE");
    return std::unique_ptr<ByteSink>(std::make_unique<FdByteSink>(STDOUT_FILENO, "stdout"));
  }
  if (is_tcp_url(spec)) {
    ULTRON_ASSIGN_OR_RETURN(TcpEndpoint endpoint, parse_tcp_url(spec));
    return connect_tcp_sink(endpoint);
  }
  ULTRON_ASSIGN_OR_RETURN(std::unique_ptr<FdByteSink> file, create_file_sink(spec));
  return std::unique_ptr<ByteSink>(std::move(file));
}

}  // namespace ultron::cli
