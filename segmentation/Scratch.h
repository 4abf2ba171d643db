// Working memory that the preparation of several segments in turn shares (the window's preparer,
// the CLI's layers, the benchmark): the intermediate buffers of one segment (cropped indicators,
// the blur's two fields, the distance to the outside) are kept for the next instead of being made
// anew. A fresh buffer costs a page fault per page at its first write, and on a virtual machine a
// fault costs microseconds; where the kernel has no huge page at hand (after many large buffers
// came and went) a segment's fresh buffers took longer than its arithmetic. The results
// (smoothedIndicator's volume, signedDistance's field) never live here: they are made fresh.
//
// While a Scratch lives it holds the largest buffers asked of it so far: at most one smoothing
// crop's indicator and two float fields (the box of the largest segment grown by a few voxels), and
// one distance crop's two indicators. One Scratch per thread; a function given none uses its own.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "io/data/FreshMemory.h"

namespace cv::seg {

class Scratch {
  public:
    // Float buffer `slot` (0 or 1) of `count` values, for a caller that writes all of them: what it
    // held before is left there. Its memory is kept when it has room, else made fresh.
    std::vector<float>& floats(int slot, std::size_t count) {
        std::vector<float>& v = floats_[std::size_t(slot)];
        if (v.capacity() >= count)
            v.resize(count);
        else
            renew(v, count, 0.0f);
        return v;
    }
    // Byte buffer `slot` (0 or 1) of `count` zeros.
    std::vector<uint8_t>& zeros(int slot, std::size_t count) {
        std::vector<uint8_t>& v = bytes_[std::size_t(slot)];
        if (v.capacity() >= count)
            v.assign(count, 0);
        else
            renew(v, count, uint8_t{0});
        return v;
    }

  private:
    template <typename T>
    static void renew(std::vector<T>& v, std::size_t count, const T& value) {
        std::vector<T>().swap(v);  // the old memory back before the new is made
        v = io::freshVector<T>(count, value);
    }
    std::array<std::vector<float>, 2> floats_;
    std::array<std::vector<uint8_t>, 2> bytes_;
};

}  // namespace cv::seg
