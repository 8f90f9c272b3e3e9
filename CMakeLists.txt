cmake_minimum_required(VERSION 3.18)
project(ultron VERSION 0.1.0 LANGUAGES C CXX)

# Release unless the caller asks otherwise: the codec's numbers mean nothing in Debug.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(ULTRON_ENCODER "Build the encoder side (needs CGAL, Eigen and meshoptimizer)" ON)
option(ULTRON_TESTS "Build the test suite" ON)
option(ULTRON_BENCH "Build the benchmarks" ON)
option(ULTRON_SERVER "Build ultron-server" ON)
option(ULTRON_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(ULTRON_FUZZ "Build libFuzzer targets (needs clang)" OFF)

if(ULTRON_SANITIZE)
  # float-cast-overflow (a NaN or huge double converted to an integer) is not
  # part of GCC's -fsanitize=undefined: asked for by name.
  add_compile_options(-fsanitize=address,undefined,float-cast-overflow -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined,float-cast-overflow)
  add_link_options(-fsanitize=address,undefined,float-cast-overflow)
endif()
if(ULTRON_FUZZ)
  # Fuzzing builds skip checksum verification so the fuzzer reaches the parsers behind it.
  add_compile_definitions(ULTRON_FUZZING_BUILD=1)
  # Undefined behaviour aborts (a finding), as in ULTRON_SANITIZE builds.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

add_compile_options(-Wall -Wextra)

find_package(PkgConfig REQUIRED)
find_package(Threads REQUIRED)
find_package(draco REQUIRED)
find_package(zstd REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
pkg_check_modules(XXHASH REQUIRED IMPORTED_TARGET libxxhash)
pkg_check_modules(LIBUV REQUIRED IMPORTED_TARGET libuv)
if(ULTRON_ENCODER)
  find_package(Eigen3 3.3 REQUIRED NO_MODULE)
  find_package(CGAL REQUIRED)
endif()

add_subdirectory(lib)
add_subdirectory(tools)
if(ULTRON_SERVER AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/server/CMakeLists.txt)
  add_subdirectory(server)
endif()
if(ULTRON_TESTS)
  find_package(GTest REQUIRED)
  enable_testing()
  add_subdirectory(tests)
endif()
if(ULTRON_BENCH AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
# Always: the corpus replay tests run in every build; the libFuzzer binaries
# only under ULTRON_FUZZ.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/CMakeLists.txt)
  add_subdirectory(fuzz)
endif()
