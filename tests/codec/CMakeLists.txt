ultron_test(codec_test
  SOURCES range_coder_test.cpp traversal_test.cpp motion_refinement_test.cpp surface_rounding_test.cpp segment_codec_test.cpp segment_errors_test.cpp robustness_test.cpp position_predictor_test.cpp ../mesh/test_meshes.cpp
  DEPS ultron_codec ultron_sample)
target_include_directories(codec_test PRIVATE ${CMAKE_SOURCE_DIR}/lib/codec)
