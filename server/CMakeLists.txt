# ultron-server: HTTP/1.1 on libuv, requests parsed by llhttp. Serves bytes and
# never decodes meshes, so it links only the container (design.md §2).
set(LLHTTP_SOURCE_DIR /usr/share/llhttp CACHE PATH "llhttp's C sources (Debian: node-llhttp)")
set(LLHTTP_INCLUDE_DIR /usr/share/include/llhttp CACHE PATH "Directory of llhttp.h (Debian: node-llhttp)")
foreach(f ${LLHTTP_SOURCE_DIR}/api.c ${LLHTTP_SOURCE_DIR}/http.c ${LLHTTP_SOURCE_DIR}/llhttp.c ${LLHTTP_INCLUDE_DIR}/llhttp.h)
  if(NOT EXISTS ${f})
    message(FATAL_ERROR "ultron-server needs llhttp's C sources: ${f} is missing. Install Debian's node-llhttp "
                        "(scripts/setup does), set LLHTTP_SOURCE_DIR/LLHTTP_INCLUDE_DIR, or configure with -DULTRON_SERVER=OFF.")
  endif()
endforeach()
add_library(ultron_llhttp STATIC ${LLHTTP_SOURCE_DIR}/api.c ${LLHTTP_SOURCE_DIR}/http.c ${LLHTTP_SOURCE_DIR}/llhttp.c)
target_include_directories(ultron_llhttp SYSTEM PUBLIC ${LLHTTP_INCLUDE_DIR})
target_compile_options(ultron_llhttp PRIVATE -w)  # generated code, not ours to warn about

# Everything but main: the unit tests link it too.
add_library(ultron_server_core STATIC
  range.cpp request_target.cpp catalogue.cpp served_file.cpp http_request.cpp response.cpp splice_plan.cpp
  index_json.cpp chunk_check.cpp body_source.cpp routes.cpp request_log.cpp live_tail.cpp connection.cpp server.cpp socket_address.cpp)
target_include_directories(ultron_server_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ultron_server_core PUBLIC ultron_container ultron_net ultron_llhttp PkgConfig::LIBUV
                      PRIVATE nlohmann_json::nlohmann_json)

add_executable(ultron-server main.cpp)
target_link_libraries(ultron-server PRIVATE ultron_server_core ultron_cli_checks CLI11::CLI11)

# The load client of bench/server_load.sh (not a test: it needs minutes and many sockets).
if(ULTRON_BENCH AND EXISTS ${CMAKE_SOURCE_DIR}/bench/server_load.cpp)
  add_executable(ultron-server-load ${CMAKE_SOURCE_DIR}/bench/server_load.cpp ${CMAKE_SOURCE_DIR}/tools/ultron/http_client.cpp)
  target_include_directories(ultron-server-load PRIVATE ${CMAKE_SOURCE_DIR}/tools/ultron)
  target_link_libraries(ultron-server-load PRIVATE ultron_common PkgConfig::LIBUV)
endif()
