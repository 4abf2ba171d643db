// Large buffers made fresh (a volume as it is decoded, a label map, a distance field): their memory
// comes from the kernel page by page, each page costing a fault at its first write. Where the
// kernel hands out transparent huge pages on request (madvise; Debian's default), asking for them
// makes that first write one fault per 2 MiB instead of one per 4 KiB. On a virtual machine a fault
// costs microseconds: filling a fresh GiB took 2.2 s here with 4 KiB pages and 0.09 s with huge
// pages, most of what reading a 512x512x600 series or making a liver's distance field spent. Where
// huge pages are off (or not Linux) the buffers are plain, the values the same.
#pragma once

#include <cstddef>
#include <vector>

namespace clearview::io {

// Asks for huge pages over the 2 MiB-aligned part of [data, data + bytes), before anything there
// is written. Nothing happens for less than 4 MiB, or where the system refuses.
void adviseHugePages(void* data, std::size_t bytes);

// `count` copies of `value` in a vector whose memory was advised before it was first written.
template <typename T>
std::vector<T> freshVector(std::size_t count, const T& value = T()) {
    std::vector<T> v;
    v.reserve(count);  // allocated, not yet touched
    adviseHugePages(v.data(), count * sizeof(T));
    v.resize(count, value);
    return v;
}

}  // namespace clearview::io
