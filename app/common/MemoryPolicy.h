// How the programs ask glibc to manage memory. Reading a series decodes slice after slice into
// buffers of a few hundred kB to a few MB; by default glibc maps each such buffer afresh and
// unmaps it when freed, so every page of the next one faults again, and on a virtual machine a
// page fault is dear: reading a 512x512x600 series took 430,000 page faults, 11 of its 16 s
// here. Served from the heap and kept for reuse when freed, the same read takes 82,000 faults
// and 4.3 s. Peak memory is unchanged (the buffers are reused, not added).
#pragma once

#include <malloc.h>

#include <climits>

namespace clearview::app {

// Call first thing in main(): blocks up to 32 MB (glibc's largest heap threshold) come from the
// heap, and freed heap memory stays with the process for the next block.
inline void reuseFreedMemory() {
    mallopt(M_MMAP_THRESHOLD, 32 << 20);
    mallopt(M_TRIM_THRESHOLD, INT_MAX);
}

}  // namespace clearview::app
