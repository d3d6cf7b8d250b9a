#include "server/memory_release.h"

#include <malloc.h>
#include <unistd.h>

#include <fstream>

namespace mspddp::server {

int64_t ResidentBytes() {
  std::ifstream statm("/proc/self/statm");
  int64_t size_pages = 0, resident_pages = 0;
  if (!(statm >> size_pages >> resident_pages)) return 0;
  return resident_pages * sysconf(_SC_PAGESIZE);
}

MemoryRelease ReleaseFreedMemory(int64_t total_steps, int64_t threshold_steps) {
  MemoryRelease out;
  if (total_steps < threshold_steps) return out;
#ifdef MSPDDP_SANITIZED
    // ASan and TSan replace malloc: glibc's arenas are never set up, and malloc_trim walking them
    // crashed the ASan server (SEGV in mtrim) after a large cancelled call.
#else
  out.resident_before = ResidentBytes();
  malloc_trim(0);
  out.trimmed = true;
  out.resident_after = ResidentBytes();
#endif
  return out;
}

}  // namespace mspddp::server
