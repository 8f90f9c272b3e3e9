ultron_module(common SOURCES status.cpp byte_io.cpp checksum.cpp DEPS PkgConfig::XXHASH)
