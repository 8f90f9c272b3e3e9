ultron_test(tracking_test SOURCES tracking_test.cpp block_cholesky_test.cpp fold_check_test.cpp fan_search_test.cpp normal_at_test.cpp
            surface_walk_test.cpp color_term_test.cpp ../mesh/test_meshes.cpp
            DEPS ultron_tracking ultron_encoder ultron_decoder ultron_sample)
target_include_directories(tracking_test PRIVATE ${CMAKE_SOURCE_DIR}/lib/tracking ${CMAKE_SOURCE_DIR}/lib/encoder)
