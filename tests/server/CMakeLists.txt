# ultron-server: unit tests of its pure parts and of the decoder's HTTP client
# (gtest), and shell tests against a running server with curl, the decoder
# and nginx.
if(NOT TARGET ultron-server)
  return()
endif()

ultron_test(server_test
  SOURCES range_test.cpp request_target_test.cpp catalogue_test.cpp splice_test.cpp http_request_test.cpp
          response_test.cpp http_client_test.cpp
          ${ULTRON_TESTS_ROOT}/container/ult_test_util.cpp ${CMAKE_SOURCE_DIR}/tools/ultron/http_client.cpp
          ${CMAKE_SOURCE_DIR}/tools/ultron/index_json_table.cpp
  DEPS ultron_server_core nlohmann_json::nlohmann_json)
target_include_directories(server_test PRIVATE ${CMAKE_SOURCE_DIR}/tools/ultron)

# The shell tests make their .ult files with the encoder.
if(ULTRON_ENCODER)
  foreach(t http nginx)
    add_test(NAME server_${t}
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/server_${t}_test.sh $<TARGET_FILE:ultron-server>
                     $<TARGET_FILE:ultron> ${CMAKE_CURRENT_BINARY_DIR}/work/${t})
    set_tests_properties(server_${t} PROPERTIES TIMEOUT 120)
  endforeach()
endif()

# Abusive clients (no encoder needed: the files are plain bytes). 3000
# connect/close cycles; VmRSS may grow by 1 MiB over them (measured: 0 kB;
# one leaked connection per cycle, over 2 kB each, would be 6 MB). Sanitizer
# builds hold up to 8 MB of freed memory in ASan's quarantine (the script
# sets its size) and their leak check runs when the server exits: 12 MiB there
# (measured: 600 kB).
set(abuse_cycles 3000)
if(ULTRON_SANITIZE)
  set(abuse_rss_kb 12288)
else()
  set(abuse_rss_kb 1024)
endif()
add_test(NAME server_abuse
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/server_abuse_test.sh $<TARGET_FILE:ultron-server>
                 ${CMAKE_CURRENT_BINARY_DIR}/work/abuse ${abuse_cycles} ${abuse_rss_kb})
set_tests_properties(server_abuse PROPERTIES TIMEOUT 120)
