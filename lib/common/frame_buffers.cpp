#include "ultron/frame_buffers.h"

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace ultron {

void keep_frame_buffers() {
#if defined(__GLIBC__)
  // The trim threshold alone would pin the mmap one at its 128 KiB start,
  // so it goes only with it.
  if (mallopt(M_MMAP_THRESHOLD, 32 << 20) == 1) mallopt(M_TRIM_THRESHOLD, 32 << 20);
#endif
}

}  // namespace ultron
