ultron_test(encoder_test SOURCES keyframe_machine_test.cpp key_simplification_test.cpp stream_encoder_test.cpp
            DEPS ultron_encoder ultron_decoder ultron_metrics ultron_sample)
target_include_directories(encoder_test PRIVATE ${CMAKE_SOURCE_DIR}/lib/encoder ${CMAKE_SOURCE_DIR}/lib/codec)
