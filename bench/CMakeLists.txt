# Benchmarks (not tests): Google Benchmark binaries in <build>/bin, and report
# scripts (compare.sh) that drive the CLIs against draco_encoder.
add_executable(codec_bench codec_bench.cpp bench_main.cpp)
target_compile_definitions(codec_bench PRIVATE ULTRON_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
target_link_libraries(codec_bench PRIVATE ultron_codec ultron_mesh ultron_sample benchmark::benchmark draco::draco)
if(ULTRON_ENCODER)
  add_executable(tracking_bench tracking_bench.cpp bench_main.cpp)
  target_compile_definitions(tracking_bench PRIVATE ULTRON_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  target_include_directories(tracking_bench PRIVATE ${CMAKE_SOURCE_DIR}/lib/tracking ${CMAKE_SOURCE_DIR}/lib/encoder)
  target_link_libraries(tracking_bench PRIVATE ultron_tracking ultron_encoder ultron_codec ultron_sample benchmark::benchmark)
endif()
