#include "common/allocator_tuning.h"

#include <cstddef>  // defines __GLIBC__ when the C library is glibc

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace ik {
namespace {

constexpr int kMmapThresholdBytes = 16 << 20;
constexpr int kTrimThresholdBytes = 32 << 20;

}  // namespace

void TuneAllocatorForLargeMessages() {
#if defined(__GLIBC__)
  // Setting either also turns off glibc's dynamic threshold, which would
  // otherwise move them again.
  mallopt(M_MMAP_THRESHOLD, kMmapThresholdBytes);
  mallopt(M_TRIM_THRESHOLD, kTrimThresholdBytes);
#endif
}

}  // namespace ik
