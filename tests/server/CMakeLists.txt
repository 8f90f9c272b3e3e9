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
