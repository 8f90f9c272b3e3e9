# The .ult container: library tests (gtest) and the info/cut/verify CLI (shell).
ultron_test(container_test
  SOURCES ult_test_util.cpp reader_test.cpp reader_damage_test.cpp writer_test.cpp demuxer_test.cpp splice_test.cpp repair_test.cpp golden_test.cpp format_test.cpp
  DEPS ultron_container)
