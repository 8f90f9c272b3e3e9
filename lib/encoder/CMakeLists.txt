ultron_module(encoder SOURCES keyframe_machine.cpp stream_encoder.cpp DEPS ultron_codec ultron_container)
