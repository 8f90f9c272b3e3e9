# meshoptimizer simplifies key frames (key_simplification.h); the decoder
# never needs it.
find_package(meshoptimizer REQUIRED)
ultron_module(encoder SOURCES keyframe_machine.cpp key_simplification.cpp stream_encoder.cpp DEPS ultron_codec ultron_container)
target_link_libraries(ultron_encoder PRIVATE meshoptimizer::meshoptimizer)
