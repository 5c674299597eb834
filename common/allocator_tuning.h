// Process-wide malloc settings for programs that move large gRPC messages
// (ikd, ik). Not for libraries: it changes the allocator for the whole
// process, so only a main() calls it, before any thread starts.
#ifndef IK_COMMON_ALLOCATOR_TUNING_H_
#define IK_COMMON_ALLOCATOR_TUNING_H_

namespace ik {

// Keeps freed buffers of up to 16 MiB in the heap for reuse instead of
// returning them to the kernel (glibc's M_MMAP_THRESHOLD and
// M_TRIM_THRESHOLD). With glibc's defaults every 10k-target SolveBatch call
// mmaps and unmaps its ~160 KB request and ~410 KB answer buffers and the
// kernel zero-fills them again: ~190 page faults per call on each side, a
// sixth of ikd's CPU under batch load (BENCHMARKS.md). The price is RSS that
// stays at the peak working set (bounded by --max-batch and --threads)
// instead of falling back after a burst; up to 32 MiB may stay free at the
// top of each heap. No-op where the C library is not glibc.
void TuneAllocatorForLargeMessages();

}  // namespace ik

#endif  // IK_COMMON_ALLOCATOR_TUNING_H_
