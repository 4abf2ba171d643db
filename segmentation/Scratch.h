// Working memory that the preparation of several segments in turn shares (the window's preparer,
// the CLI's layers, the benchmark): the intermediate buffers of one segment (cropped indicators,
// the blur's two fields, the distance to the outside) are kept for the next instead of being made
// anew. A fresh buffer costs a page fault per page at its first write, and on a virtual machine
// memory freed a while before is slow to touch again: the same liver's smoothing took 160 ms right
// after another segment's and 270-560 ms after other work. The results (smoothedIndicator's
// volume, signedDistance's field) never live here: they are made fresh.
//
// While a Scratch lives it holds the largest buffers asked of it so far: four float fields (the
// largest segment's box grown by a few voxels: the blur's two, and the surface level's sums and
// weights) and two byte indicators (one distance crop: the box grown by the readout margin). One
// Scratch per thread; a function given none uses its own.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/FreshMemory.h"

namespace clearview::seg {

class Scratch {
  public:
    // Float buffer `slot` (0 to 3) of `count` values, for a caller that writes all of them: what it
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
        v = freshVector<T>(count, value);
    }
    std::array<std::vector<float>, 4> floats_;
    std::array<std::vector<uint8_t>, 2> bytes_;
};

}  // namespace clearview::seg
