# Benchmarks (not tests): Google Benchmark binaries in <build>/bin, and report
# scripts (compare.sh) that drive the CLIs against draco_encoder.
add_executable(codec_bench codec_bench.cpp)
target_compile_definitions(codec_bench PRIVATE ULTRON_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
target_link_libraries(codec_bench PRIVATE ultron_codec ultron_mesh ultron_sample benchmark::benchmark draco::draco)
