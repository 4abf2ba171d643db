// The one place where the voxel data of a volume or label file is sized and decoded. Every reader
// of NIfTI, NRRD, MetaImage and VTK XML image files describes where its voxels lie (VoxelData:
// files, offsets, compression, type) from its own header parser; the size of what will be held is
// checked against the volume budget before anything is allocated (checkReadAllowance), and
// decodeVoxels() then streams the values out in chunks: it reads only regular files, never more
// bytes than the header declares (a decompression bomb stops there), and refuses data that ends
// early instead of filling with zeros. No ITK, VTK or DCMTK here.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <new>
#include <string>
#include <vector>

#include "core/Error.h"

namespace clearview::io {

enum class VoxelType { Int8, UInt8, Int16, UInt16, Int32, UInt32, Int64, UInt64, Float32, Float64 };
int bytesOf(VoxelType t);
const char* nameOf(VoxelType t);  // "16-bit signed integer", ...

// One stretch of stored voxel bytes: a span of a file or of bytes already in memory (decoded from
// base64), raw, compressed (zlib or gzip, one stream or several gzip members) or as text numbers.
struct VoxelPart {
    enum class Encoding { Raw, Compressed, Text };
    std::string file;                          // read from this file, unless `bytes` is set
    std::shared_ptr<const std::string> bytes;  // or from these bytes
    std::uint64_t offset = 0;                  // where the part starts
    std::uint64_t length = 0;                  // stored bytes of the part; 0: to the end
    bool fromEnd = false;                      // raw: the voxels are the part's last bytes
    std::uint64_t skipDecoded = 0;             // compressed: decoded bytes before the voxels
    // Compressed: the bytes this part inflates to where its header says (a VTK block), 0 where
    // only the whole is declared. A part never yields more, and one that yields less is refused.
    std::uint64_t inflatedLength = 0;
    Encoding encoding = Encoding::Raw;
};

// Where and how a file stores its values: dims[0] x dims[1] x dims[2] voxels (i fastest) of
// `layers` interleaved values each, stored as `type`; a stored value s means s * slope + intercept.
struct VoxelData {
    std::array<std::size_t, 3> dims{0, 0, 0};
    std::size_t layers = 1;
    VoxelType type = VoxelType::UInt8;
    bool bigEndian = false;
    double slope = 1, intercept = 0;
    std::vector<VoxelPart> parts;  // concatenated in this order

    std::size_t values() const { return dims[0] * dims[1] * dims[2] * layers; }
    std::uint64_t bytes() const { return std::uint64_t(values()) * std::uint64_t(bytesOf(type)); }
};

// The volume budget, in bytes (the 16-bit volume texture, --volume-budget) a read is held to:
// `budgetBytes`, or when it is 0 the default: $CLEARVIEW_VOLUME_BUDGET_MB, else 2 GB.
std::size_t volumeBudgetOrDefault(std::size_t budgetBytes);

// Refuses, naming the file and its size, an image whose reading would hold more than twice the
// volume budget at once: `bytesPerValue` bytes for each of the dims x layers values, plus
// `extraBytes`. Call it with the header's sizes before allocating anything. Dimensions of 0 or
// products that overflow are refused too. Throws InputError. What it allowed is what a read that
// then runs out of memory reports (readingFile below).
void checkReadAllowance(const std::string& path, const std::array<double, 3>& dims, double layers,
                        double bytesPerValue, std::size_t budgetBytes, double extraBytes = 0);

// Runs `read`, the reading of one file, so that a failed allocation anywhere in it (the budget
// allowed more than the machine has, a library's own buffers) comes out as the InputError "not
// enough memory to read FILE (N MB needed)", N what checkReadAllowance() allowed during it, never
// as a bare std::bad_alloc.
template <typename Read>
auto readingFile(const std::string& path, Read&& read) -> decltype(read());

// "512x512x300 voxels"
std::string voxelSize(const std::array<std::size_t, 3>& dims);

// Checks that every file part can be read (a regular file, beside the header: the caller resolves
// the names; missing ones are counted) and, with `sizes`, that the data hold what the header
// declares, before anything the size of the image is allocated; refuses otherwise, naming `path`
// (the header) and the part. Uncompressed parts: their bytes. Compressed parts: zlib packs at most
// kMaxInflateRatio bytes into one, so data that would have to inflate more are refused at once;
// data that must inflate more than kCheckedInflateRatio times to a large image (a stream of
// zeros, a bomb cut short) are inflated once without being kept, up to the declared size, and
// refused if they end before it or hold one value throughout (nothing to show). Every compressed
// part with an inflated length of its own must yield it. Throws InputError.
void checkVoxelParts(const VoxelData& data, const std::string& path, bool sizes = true);
inline constexpr double kMaxInflateRatio = 1032;  // deflate's limit: 258 bytes in 2 bits
inline constexpr double kCheckedInflateRatio = 10;
inline constexpr std::uint64_t kCheckedInflateBytes = std::uint64_t(32) << 20;

// Decodes every value in order (layer fastest, then i, j, k), calling sink(values, n, first) with
// chunks of values as doubles (the scaling applied), `first` the index of values[0]. progress
// (0..1) may cancel (clearview::Cancelled). Throws InputError naming `path` for data that ends
// early, is damaged, or a part that cannot be read.
using VoxelSink = std::function<void(const double* values, std::size_t n, std::size_t first)>;
void decodeVoxels(const VoxelData& data, const std::string& path, const VoxelSink& sink,
                  const std::function<bool(double)>& progress = {});

// Values as the volume's 16-bit voxels: whole numbers rounded, those beyond -32768..32767 clipped
// and counted; NaN or infinite values refused (counted, with the first voxel named).
struct Int16Converter {
    explicit Int16Converter(std::vector<int16_t>& out) : out_(out) {}
    void operator()(const double* values, std::size_t n, std::size_t first);
    // Throws InputError for values that are not numbers; returns the notice for clipped values
    // (empty when none were).
    std::string finish(const std::string& path, const std::array<std::size_t, 3>& dims) const;

  private:
    std::vector<int16_t>& out_;
    std::size_t clipped_ = 0, nonFinite_ = 0, firstNonFinite_ = 0;
    double lowest_ = 0, highest_ = 0;
};

// At most n bytes from the start of the decompressed contents of a gzip or zlib file (fewer when
// it is shorter). Throws InputError naming `path` when it is not compressed data.
std::string decompressedHead(const std::string& path, std::size_t n);

// "(12, 3, 40)": the voxel of linear index n on a grid of `dims`.
std::string voxelIndexText(std::size_t n, const std::array<std::size_t, 3>& dims);

// ---- readingFile ----

// The most checkReadAllowance() allowed on this thread since the last `reset` (0: nothing yet).
std::uint64_t allowedReadBytes(bool reset = false);
// "not enough memory to read FILE (N MB needed)"; without the figure when `neededBytes` is 0.
std::string notEnoughMemory(const std::string& path, std::uint64_t neededBytes);

template <typename Read>
auto readingFile(const std::string& path, Read&& read) -> decltype(read()) {
    allowedReadBytes(true);
    try {
        return read();
    } catch (const std::bad_alloc&) {
        throw InputError(notEnoughMemory(path, allowedReadBytes()));
    }
}

}  // namespace clearview::io
