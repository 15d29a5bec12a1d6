#pragma once
/// @file
/// fftuned's allocator settings, header-only so that the benchmarks measure the kernels with the
/// allocator the daemon runs them with.
///
/// Long trials (10⁶ samples = 8 MB per channel) would otherwise be mmapped and unmapped per
/// buffer; on a virtual machine the page faults of fresh mappings cost more than the filtering
/// itself (docs/performance.md: a 10⁶-sample stable inversion 162 → 58 ms; the ΔF search's
/// 570 KB column matrix and its QR copy, 1.8 ms of page faults per search). Buffers up to 64 MiB
/// come from the heap and up to 128 MiB of freed heap stay mapped.
///
/// One arena for all threads: glibc gives each thread an arena of its own, and a thread arena
/// unmaps a whole sub-heap as soon as it is free, whatever M_TRIM_THRESHOLD says. A connection
/// thread reading a 9.5 MB trial upload then faulted in 27 MB afresh on every other request
/// (6 800 page faults, ≈ 90 ms of a 130 ms request on this VM, docs/performance.md "Whole
/// operations through the API"); in the main arena the freed buffers stay mapped and are reused.
#include <malloc.h>

namespace fftune::server {

inline void keep_large_buffers_in_the_heap() {
  mallopt(M_MMAP_THRESHOLD, 64 << 20);
  mallopt(M_TRIM_THRESHOLD, 128 << 20);
  mallopt(M_ARENA_MAX, 1);
}

}  // namespace fftune::server
