# The .ult container: library tests (gtest) and the info/cut/verify CLI (shell).
ultron_test(container_test
  SOURCES ult_test_util.cpp reader_test.cpp reader_damage_test.cpp writer_test.cpp demuxer_test.cpp splice_test.cpp repair_test.cpp golden_test.cpp format_test.cpp
          robustness_test.cpp
  DEPS ultron_container)

# The command-line tests make their input files with this helper.
add_executable(ult_make ult_make.cpp ult_test_util.cpp)
target_link_libraries(ult_make PRIVATE ultron_container)
add_test(NAME cli_container
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/container_cli_test.sh $<TARGET_FILE:ultron>
                 $<TARGET_FILE:ult_make> ${CMAKE_CURRENT_BINARY_DIR}/cli_work)
set_tests_properties(cli_container PROPERTIES TIMEOUT 120)
