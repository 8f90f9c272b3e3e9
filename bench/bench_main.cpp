// main() of the Google Benchmark binaries: as the CLI runs
// (ultron/frame_buffers.h), so that stages that allocate per call do not
// fault their buffers in again on every iteration.
#include <benchmark/benchmark.h>

#include "ultron/frame_buffers.h"

int main(int argc, char** argv) {
  ultron::keep_frame_buffers();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
