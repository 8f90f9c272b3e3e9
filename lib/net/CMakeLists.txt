# Live streams over TCP (libuv). Only the encoder side and the tools use it:
# the decoder-side libraries stay free of libuv.
ultron_module(net SOURCES tcp_url.cpp tcp_resolve.cpp tcp_source.cpp tcp_sink.cpp DEPS ultron_common ultron_container PkgConfig::LIBUV Threads::Threads)
