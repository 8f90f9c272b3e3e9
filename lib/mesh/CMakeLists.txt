ultron_module(mesh
  SOURCES mesh.cpp weld.cpp vertex_normals.cpp byte_source.cpp ply_reader.cpp ply_writer.cpp obj_reader.cpp obj_writer.cpp frame_source.cpp frame_sink.cpp
          frame_pattern.cpp
          frame_pump.cpp
  DEPS ultron_common Threads::Threads)
