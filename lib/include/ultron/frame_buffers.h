// Tracking makes and frees buffers of a few MB for every frame. glibc serves
// those from fresh mmaps and hands freed heap tops back, so each frame faulted
// its pages in again: encoding tvm-basketball with --tolerance took 108k minor
// faults and 0.34 s of system time, 24k and 0.11 s with the allocator told to
// keep them, for about 25 MB more peak RSS (bench/HISTORY.md). The CLI and the
// benchmarks both call this, so that a benchmark's stage costs what it costs
// in `ultron encode`.
#pragma once

namespace ultron {

// With glibc: mmap and trim thresholds of 32 MiB (the largest mmap threshold
// glibc documents; older ones refuse more). Elsewhere nothing.
void keep_frame_buffers();

}  // namespace ultron
