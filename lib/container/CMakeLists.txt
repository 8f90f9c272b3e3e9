ultron_module(container
  SOURCES chunk.cpp stream_header.cpp segment_header.cpp index.cpp byte_sink.cpp writer.cpp random_access.cpp
          resync.cpp scan.cpp index_lookup.cpp reader.cpp splice.cpp repair.cpp demuxer.cpp remote_index.cpp
  DEPS ultron_common)
