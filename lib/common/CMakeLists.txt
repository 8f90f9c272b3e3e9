ultron_module(common SOURCES status.cpp printable.cpp plain_number.cpp standard_streams.cpp frame_buffers.cpp byte_io.cpp checksum.cpp stop_signal.cpp DEPS PkgConfig::XXHASH)
