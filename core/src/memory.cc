#include "s2g/core/memory.h"

#include <malloc.h>

namespace s2g::core {

void KeepFreedBuffers() {
  mallopt(M_MMAP_THRESHOLD, 256 << 20);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
}

}  // namespace s2g::core
