# Fuzz targets: one per file, fuzz_<name>.cpp, each defining LLVMFuzzerTestOneInput.
#  - Every build makes replay_<name> (the target + replay_main.cpp, no libFuzzer)
#    and, with the test suite, the ctest test fuzz_replay_<name> that replays
#    fuzz/corpus/<name>/: every normal and sanitizer build keeps each input that
#    ever crashed fixed.
#  - Under ULTRON_FUZZ (clang) it also makes the libFuzzer binary fuzz_<name>
#    (-fsanitize=fuzzer,address,undefined). `ultron_fuzzers` builds them all;
#    fuzz/run.sh runs them (it reads targets.txt, written here).
# Adding a target is one line below plus fuzz_<name>.cpp, corpus/<name>/ and,
# if it has a format of its own, dict/<dict>.dict.
set(ULTRON_FUZZ_DIR ${CMAKE_CURRENT_SOURCE_DIR})
set(ULTRON_FUZZ_MANIFEST ${CMAKE_CURRENT_BINARY_DIR}/targets.txt)
file(WRITE ${ULTRON_FUZZ_MANIFEST} "# name binary corpus dictionary (written by fuzz/CMakeLists.txt)\n")
if(ULTRON_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "ULTRON_FUZZ needs clang (CC=clang CXX=clang++): libFuzzer is part of clang")
  endif()
  add_custom_target(ultron_fuzzers)
endif()

# ultron_fuzz_target(<name> DICT <dict> LIBS <libraries...>)
function(ultron_fuzz_target name)
  cmake_parse_arguments(F "" "DICT" "LIBS" ${ARGN})
  set(source ${ULTRON_FUZZ_DIR}/fuzz_${name}.cpp)
  set(corpus ${ULTRON_FUZZ_DIR}/corpus/${name})
  set(dict "-")
  if(F_DICT)
    set(dict ${ULTRON_FUZZ_DIR}/dict/${F_DICT}.dict)
  endif()
  add_executable(replay_${name} ${source} ${ULTRON_FUZZ_DIR}/replay_main.cpp)
  target_link_libraries(replay_${name} PRIVATE ${F_LIBS})
  target_include_directories(replay_${name} PRIVATE ${ULTRON_FUZZ_DIR} ${CMAKE_SOURCE_DIR}/lib/codec)
  if(ULTRON_TESTS)
    add_test(NAME fuzz_replay_${name} COMMAND replay_${name} ${corpus})
    set_tests_properties(fuzz_replay_${name} PROPERTIES TIMEOUT 300)
  endif()
  if(ULTRON_FUZZ)
    add_executable(fuzz_${name} ${source})
    target_link_libraries(fuzz_${name} PRIVATE ${F_LIBS})
    target_include_directories(fuzz_${name} PRIVATE ${ULTRON_FUZZ_DIR} ${CMAKE_SOURCE_DIR}/lib/codec)
    target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
    add_dependencies(ultron_fuzzers fuzz_${name})
    file(APPEND ${ULTRON_FUZZ_MANIFEST} "${name} ${CMAKE_RUNTIME_OUTPUT_DIRECTORY}/fuzz_${name} ${corpus} ${dict}\n")
  endif()
endfunction()

ultron_fuzz_target(ply DICT ply LIBS ultron_mesh)
ultron_fuzz_target(ply_stream DICT ply LIBS ultron_mesh)
ultron_fuzz_target(obj DICT obj LIBS ultron_mesh)
ultron_fuzz_target(container_reader DICT ult LIBS ultron_container)
ultron_fuzz_target(demuxer DICT ult LIBS ultron_container)
ultron_fuzz_target(segment_decoder DICT segment LIBS ultron_codec)
ultron_fuzz_target(ult_decode DICT ult LIBS ultron_decoder)
ultron_fuzz_target(roundtrip LIBS ultron_codec)
# The server's request handling. Fuzzing builds configure without the server
# (-DULTRON_SERVER=OFF): its library is added here, out of `all`, so only what
# fuzz_http_request links is built (not the ultron-server executable).
if(ULTRON_FUZZ AND NOT TARGET ultron_server_core AND EXISTS ${CMAKE_SOURCE_DIR}/server/CMakeLists.txt)
  add_subdirectory(${CMAKE_SOURCE_DIR}/server ${CMAKE_BINARY_DIR}/server EXCLUDE_FROM_ALL)
endif()
if(TARGET ultron_server_core)
  ultron_fuzz_target(http_request DICT http LIBS ultron_server_core)
endif()
