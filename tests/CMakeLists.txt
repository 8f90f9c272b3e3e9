include(GoogleTest)
set(ULTRON_TESTS_ROOT ${CMAKE_CURRENT_SOURCE_DIR})

# Tests that read ../shared/data skip themselves when it is absent.
set(ULTRON_SHARED_DATA "${CMAKE_SOURCE_DIR}/../shared/data" CACHE PATH "Real mesh sequences for optional tests")

function(ultron_test name)
  cmake_parse_arguments(T "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_DEPS} GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${ULTRON_TESTS_ROOT})
  target_compile_definitions(${name} PRIVATE ULTRON_SHARED_DATA="${ULTRON_SHARED_DATA}"
                                             ULTRON_TEST_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

# Command-line tests: shell scripts that drive bin/ultron like a user does.
# Arguments after the script are passed to it after the shared data directory.
function(ultron_cli_test name script)
  add_test(NAME ${name} COMMAND bash ${ULTRON_TESTS_ROOT}/cli/${script} $<TARGET_FILE:ultron>
                                     ${CMAKE_CURRENT_BINARY_DIR}/cli_work/${name} ${ULTRON_SHARED_DATA} ${ARGN})
  set_tests_properties(${name} PROPERTIES TIMEOUT 900)
endfunction()

ultron_test(common_test SOURCES common/byte_io_test.cpp common/status_test.cpp common/stop_signal_test.cpp common/plain_number_test.cpp DEPS ultron_common)
ultron_test(mesh_test
  SOURCES mesh/ply_test.cpp mesh/weld_test.cpp mesh/ply_stream_test.cpp mesh/ply_errors_test.cpp mesh/obj_test.cpp
          mesh/frame_io_test.cpp mesh/frame_pump_test.cpp mesh/robustness_test.cpp mesh/test_meshes.cpp
  DEPS ultron_mesh)
ultron_test(sample_test SOURCES sample/sample_test.cpp DEPS ultron_sample)
if(ULTRON_ENCODER)
  ultron_test(metrics_test SOURCES metrics/frame_error_test.cpp mesh/test_meshes.cpp DEPS ultron_metrics ultron_sample)
  ultron_cli_test(cli_synth_eval synth_eval_test.sh)
  ultron_cli_test(cli_encode_decode encode_decode_test.sh)
  # The bad-input matrix at the command line (fuzz/README.md lists what is
  # where). Sanitizer builds run several times slower and use more memory:
  # smaller sizes and a looser memory bound there.
  if(ULTRON_SANITIZE)
    set(hard_components 100000)
    set(hard_slowdown 3)
    set(kill_runs 12)
    set(live_rss_kb 393216)
  else()
    set(hard_components 1000000)
    set(hard_slowdown 1)
    set(kill_runs 30)
    set(live_rss_kb 65536)
  endif()
  # A frame of a million tiny components must encode in bounded time and memory.
  ultron_cli_test(cli_hard_meshes hard_meshes_test.sh ${hard_components} ${hard_slowdown})
  ultron_cli_test(cli_bad_frames bad_frames_test.sh)
  # SIGKILL at random moments, many times.
  ultron_cli_test(cli_kill_encoder kill_encoder_test.sh ${kill_runs})
  add_executable(ult_checksum cli/ult_checksum.cpp)
  target_link_libraries(ult_checksum PRIVATE ultron_mesh)
  add_test(NAME cli_bad_ult COMMAND bash ${ULTRON_TESTS_ROOT}/cli/bad_ult_test.sh $<TARGET_FILE:ultron>
                                    $<TARGET_FILE:ult_checksum> ${CMAKE_CURRENT_BINARY_DIR}/cli_work/cli_bad_ult)
  set_tests_properties(cli_bad_ult PROPERTIES TIMEOUT 600)
  # The live test's TCP and stdin producer is a native helper: Python starts too slowly on a loaded machine.
  add_executable(live_peer cli/live_peer.cpp)
  add_test(NAME cli_live COMMAND bash ${ULTRON_TESTS_ROOT}/cli/live_test.sh $<TARGET_FILE:ultron>
                                 ${CMAKE_CURRENT_BINARY_DIR}/cli_work/cli_live $<TARGET_FILE:live_peer> ${live_rss_kb})
  set_tests_properties(cli_live PROPERTIES TIMEOUT 900)
endif()

foreach(module container net codec decoder encoder tracking server)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
