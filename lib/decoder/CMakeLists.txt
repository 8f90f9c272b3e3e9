# The decoder side: container + codec; no CGAL, no Eigen.
ultron_module(decoder SOURCES decode_packet.cpp streaming_decoder.cpp segment_reader.cpp DEPS ultron_codec ultron_container)
