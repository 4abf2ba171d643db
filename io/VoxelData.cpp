#include "io/VoxelData.h"

#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <optional>

#include "core/BoundedFile.h"
#include "core/Error.h"
#include "core/Volume.h"

namespace clearview::io {

int bytesOf(VoxelType t) {
    switch (t) {
        case VoxelType::Int8:
        case VoxelType::UInt8:
            return 1;
        case VoxelType::Int16:
        case VoxelType::UInt16:
            return 2;
        case VoxelType::Int32:
        case VoxelType::UInt32:
        case VoxelType::Float32:
            return 4;
        case VoxelType::Int64:
        case VoxelType::UInt64:
        case VoxelType::Float64:
            return 8;
    }
    return 1;
}

const char* nameOf(VoxelType t) {
    switch (t) {
        case VoxelType::Int8:
            return "8-bit signed integers";
        case VoxelType::UInt8:
            return "8-bit unsigned integers";
        case VoxelType::Int16:
            return "16-bit signed integers";
        case VoxelType::UInt16:
            return "16-bit unsigned integers";
        case VoxelType::Int32:
            return "32-bit signed integers";
        case VoxelType::UInt32:
            return "32-bit unsigned integers";
        case VoxelType::Int64:
            return "64-bit signed integers";
        case VoxelType::UInt64:
            return "64-bit unsigned integers";
        case VoxelType::Float32:
            return "32-bit floating-point numbers";
        case VoxelType::Float64:
            return "64-bit floating-point numbers";
    }
    return "";
}

std::size_t volumeBudgetOrDefault(std::size_t budgetBytes) {
    if (budgetBytes > 0)
        return budgetBytes;
    if (const char* mb = std::getenv("CLEARVIEW_VOLUME_BUDGET_MB"); mb && *mb) {
        char* end = nullptr;
        const unsigned long long v = std::strtoull(mb, &end, 10);
        if (end && *end == 0 && v > 0 && v <= (1ull << 24))
            return std::size_t(v) << 20;
    }
    return std::size_t(2) << 30;
}

std::string voxelSize(const std::array<std::size_t, 3>& dims) {
    return std::to_string(dims[0]) + "x" + std::to_string(dims[1]) + "x" + std::to_string(dims[2]) +
           " voxels";
}

std::string voxelIndexText(std::size_t n, const std::array<std::size_t, 3>& dims) {
    const std::size_t nx = std::max<std::size_t>(dims[0], 1),
                      ny = std::max<std::size_t>(dims[1], 1);
    return "(" + std::to_string(n % nx) + ", " + std::to_string(n / nx % ny) + ", " +
           std::to_string(n / nx / ny) + ")";
}

namespace {

thread_local std::uint64_t allowedBytes = 0;

}  // namespace

std::uint64_t allowedReadBytes(bool reset) {
    if (reset)
        allowedBytes = 0;
    return allowedBytes;
}

std::string notEnoughMemory(const std::string& path, std::uint64_t neededBytes) {
    return "not enough memory to read " + path +
           (neededBytes > 0
                ? " (" + std::to_string((neededBytes + (std::uint64_t(1) << 20) - 1) >> 20) +
                      " MB needed)"
                : "");
}

void checkReadAllowance(const std::string& path, const std::array<double, 3>& dims, double layers,
                        double bytesPerValue, std::size_t budgetBytes, double extraBytes) {
    auto text = [](double v) {
        char s[32];
        std::snprintf(s, sizeof s, "%.0f", v);
        return std::string(s);
    };
    for (int a = 0; a < 3; ++a)
        if (!(dims[a] >= 1) || !std::isfinite(dims[a]))
            throw InputError(path + ": the image has no voxels along its " + "ijk"[a] +
                             " axis (size " + text(dims[a]) + ")");
    if (!(layers >= 1) || !std::isfinite(layers))
        throw InputError(path + ": the image holds no values");
    const double budget = double(volumeBudgetOrDefault(budgetBytes));
    const double need = dims[0] * dims[1] * dims[2] * layers * bytesPerValue + extraBytes;
    const std::string size = text(dims[0]) + "x" + text(dims[1]) + "x" + text(dims[2]) + " voxels" +
                             (layers > 1 ? " of " + text(layers) + " layers" : "");
    if (!(need <= 2 * budget))
        throw InputError(path + ": the image is " + size + "; reading it would take " +
                         (std::isfinite(need) && need < 1e19 ? byteSize(std::uint64_t(need))
                                                             : "far more memory than exists") +
                         ", more than twice the volume budget of " +
                         byteSize(std::uint64_t(budget)) +
                         " (a larger budget: --volume-budget MB)");
    // Indices are ints elsewhere in the program.
    for (int a = 0; a < 3; ++a)
        if (dims[a] > 2147483647.0)
            throw InputError(path + ": the image is " + size + ", too long along one axis");
    allowedBytes = std::max(allowedBytes, std::uint64_t(need));
}

namespace {

// Bytes -> values, in chunks, to the sink; stops at the declared count.
class Assembler {
  public:
    Assembler(const VoxelData& d, const VoxelSink& sink,
              const std::function<bool(double)>& progress)
        : d_(d),
          sink_(sink),
          progress_(progress),
          bpv_(std::size_t(bytesOf(d.type))),
          total_(d.values()) {
        buffer_.reserve(kChunk);
    }
    bool done() const { return emitted_ + buffer_.size() >= total_; }
    std::size_t emitted() const { return emitted_ + buffer_.size(); }
    std::uint64_t bytesStillNeeded() const {
        return (std::uint64_t(total_) - emitted()) * bpv_ - std::uint64_t(carryN_);
    }

    // Takes bytes; returns how many were used (fewer when the count is reached).
    std::size_t feed(const unsigned char* p, std::size_t n) {
        std::size_t used = 0;
        while (used < n && !done()) {
            if (carryN_ > 0 || n - used < bpv_) {
                const std::size_t take = std::min(bpv_ - carryN_, n - used);
                std::memcpy(carry_ + carryN_, p + used, take);
                carryN_ += take;
                used += take;
                if (carryN_ == bpv_) {
                    pushWhole(carry_, 1);
                    carryN_ = 0;
                }
                continue;
            }
            const std::size_t whole = std::min((n - used) / bpv_, total_ - emitted());
            pushWhole(p + used, whole);
            used += whole * bpv_;
        }
        return used;
    }
    void value(double v) {
        if (!done())
            push(v * d_.slope + d_.intercept);
    }
    void flush() {
        if (buffer_.empty())
            return;
        sink_(buffer_.data(), buffer_.size(), emitted_);
        emitted_ += buffer_.size();
        buffer_.clear();
        if (progress_ && !progress_(double(emitted_) / double(std::max<std::size_t>(total_, 1))))
            throw Cancelled();
    }

  private:
    static constexpr std::size_t kChunk = 1 << 16;
    // `count` whole values from p, in the file's byte order, times slope plus intercept; the type
    // chosen once for the run (a value split across reads comes here alone, from carry_).
    void pushWhole(const unsigned char* p, std::size_t count) {
        switch (d_.type) {
            case VoxelType::Int8:
                return pushRun<int8_t>(p, count);
            case VoxelType::UInt8:
                return pushRun<uint8_t>(p, count);
            case VoxelType::Int16:
                return pushRun<int16_t>(p, count);
            case VoxelType::UInt16:
                return pushRun<uint16_t>(p, count);
            case VoxelType::Int32:
                return pushRun<int32_t>(p, count);
            case VoxelType::UInt32:
                return pushRun<uint32_t>(p, count);
            case VoxelType::Int64:
                return pushRun<int64_t>(p, count);
            case VoxelType::UInt64:
                return pushRun<uint64_t>(p, count);
            case VoxelType::Float32:
                return pushRun<float>(p, count);
            case VoxelType::Float64:
                return pushRun<double>(p, count);
        }
    }
    template <class T>
    void pushRun(const unsigned char* p, std::size_t count) {
        while (count > 0) {
            const std::size_t base = buffer_.size(), n = std::min(count, kChunk - base);
            buffer_.resize(base + n);
            double* out = buffer_.data() + base;
            for (std::size_t k = 0; k < n; ++k, p += sizeof(T)) {
                T x;
                if (d_.bigEndian) {
                    unsigned char b[sizeof(T)];
                    for (std::size_t j = 0; j < sizeof(T); ++j)
                        b[j] = p[sizeof(T) - 1 - j];
                    std::memcpy(&x, b, sizeof(T));
                } else {
                    std::memcpy(&x, p, sizeof(T));
                }
                out[k] = double(x) * d_.slope + d_.intercept;
            }
            count -= n;
            if (buffer_.size() == kChunk)
                flush();
        }
    }
    void push(double v) {
        buffer_.push_back(v);
        if (buffer_.size() == kChunk)
            flush();
    }
    const VoxelData& d_;
    const VoxelSink& sink_;
    const std::function<bool(double)>& progress_;
    std::size_t bpv_, total_, emitted_ = 0;
    std::vector<double> buffer_;
    unsigned char carry_[8] = {};
    std::size_t carryN_ = 0;
};

// A part's bytes, from its file or from memory, in order from its offset.
class PartReader {
  public:
    PartReader(const VoxelPart& part, std::uint64_t rawNeeded) : part_(part) {
        if (!part.bytes)
            file_ = std::make_unique<InputFile>(part.file, "a data file of the image");
        const std::uint64_t size = part.bytes ? part.bytes->size() : file_->size();
        std::uint64_t start = std::min(part.offset, size);
        end_ = part.length > 0 ? std::min(size, start + part.length) : size;
        if (part.fromEnd && part.encoding == VoxelPart::Encoding::Raw)
            start = end_ >= rawNeeded ? std::max(start, end_ - rawNeeded) : start;
        pos_ = start;
        if (file_)
            file_->seek(start);
    }
    std::uint64_t left() const { return end_ - pos_; }
    std::size_t read(unsigned char* out, std::size_t n) {
        n = std::size_t(std::min<std::uint64_t>(n, left()));
        std::size_t got = 0;
        if (part_.bytes) {
            std::memcpy(out, part_.bytes->data() + pos_, n);
            got = n;
        } else {
            got = file_->read(out, n);
        }
        pos_ += got;
        if (got < n)
            end_ = pos_;  // the file shrank while being read
        return got;
    }

  private:
    const VoxelPart& part_;
    std::unique_ptr<InputFile> file_;
    std::uint64_t pos_ = 0, end_ = 0;
};

std::string declared(const VoxelData& d) {
    return voxelSize(d.dims) + (d.layers > 1 ? " of " + std::to_string(d.layers) + " layers" : "") +
           " of " + nameOf(d.type) + " (" + std::to_string(d.bytes()) + " bytes)";
}

void decodeRaw(PartReader& in, Assembler& a) {
    std::vector<unsigned char> buf(1 << 20);
    while (!a.done() && in.left() > 0) {
        const std::size_t got = in.read(buf.data(), buf.size());
        if (got == 0)
            break;
        a.feed(buf.data(), got);
    }
}

// Counts the voxel bytes compressed data yield, up to what the header declares, keeping none of
// them, and whether every value is the first one: checkVoxelParts() learns whether a stream is
// whole, and not one value repeated, before the image is allocated.
class ByteCounter {
  public:
    ByteCounter(std::uint64_t declared, std::size_t bytesPerValue)
        : left_(declared), bpv_(bytesPerValue) {}
    bool done() const { return left_ == 0; }
    std::uint64_t left() const { return left_; }
    bool constant() const { return constant_; }
    std::size_t feed(const unsigned char* p, std::size_t n) {
        const std::size_t used = std::size_t(std::min<std::uint64_t>(n, left_));
        for (std::size_t k = 0; k < used && constant_;) {
            if (seen_ < bpv_) {
                first_[seen_++] = p[k++];
                continue;
            }
            // Compared a run at a time against the first value repeated.
            if (pattern_.empty())
                for (std::size_t r = 0; r < (std::size_t(1) << 16); ++r)
                    pattern_.push_back(first_[r % bpv_]);
            const std::size_t phase = std::size_t(seen_ % bpv_);
            const std::size_t run = std::min(used - k, pattern_.size() - bpv_);
            constant_ = std::memcmp(p + k, pattern_.data() + phase, run) == 0;
            k += run;
            seen_ += run;
        }
        left_ -= used;
        return used;
    }

  private:
    std::uint64_t left_, seen_ = 0;
    std::size_t bpv_;
    unsigned char first_[8] = {};
    std::vector<unsigned char> pattern_;
    bool constant_ = true;
};

// Compressed and inflated bytes in passing: one pair for all the parts of an image (a VTK image
// may have thousands of blocks).
struct InflateBuffers {
    std::vector<unsigned char> input, output;
    InflateBuffers() : input(1 << 18), output(1 << 20) {}
};

// Inflates one part into `a` (an Assembler or a ByteCounter), never past what `a` still takes nor
// past the part's own inflated length; `number` and `parts` name the part in messages.
template <typename Sink>
void decodeCompressed(PartReader& in, Sink& a, const VoxelPart& part, const std::string& path,
                      std::size_t number, std::size_t parts, InflateBuffers& buffers) {
    z_stream z{};
    if (inflateInit2(&z, 15 + 32) != Z_OK)
        throw InputError(path + ": cannot start decompressing the voxel data");
    struct End {
        z_stream* z;
        ~End() { inflateEnd(z); }
    } end{&z};
    std::vector<unsigned char>&input = buffers.input, &output = buffers.output;
    std::uint64_t skip = part.skipDecoded, yielded = 0;
    const std::uint64_t limit = part.inflatedLength;
    bool streamEnded = false;
    while (!a.done() && (limit == 0 || yielded < limit)) {
        if (z.avail_in == 0) {
            if (in.left() == 0)
                break;
            z.avail_in = uInt(in.read(input.data(), input.size()));
            z.next_in = input.data();
            if (z.avail_in == 0)
                break;
        }
        if (streamEnded) {  // another gzip member follows
            if (inflateReset(&z) != Z_OK)
                throw InputError(path + ": the compressed voxel data is damaged");
            streamEnded = false;
        }
        z.next_out = output.data();
        z.avail_out = uInt(output.size());
        const int rc = inflate(&z, Z_NO_FLUSH);
        const std::size_t produced = output.size() - z.avail_out;
        const std::size_t dropped = std::size_t(std::min<std::uint64_t>(skip, produced));
        skip -= dropped;
        std::size_t give = produced - dropped;
        if (limit > 0)
            give = std::size_t(std::min<std::uint64_t>(give, limit - yielded));
        a.feed(output.data() + dropped, give);
        yielded += give;
        if (rc == Z_STREAM_END) {
            streamEnded = true;
            continue;
        }
        if (rc == Z_BUF_ERROR && produced == 0 && z.avail_in == 0)
            continue;
        if (rc != Z_OK)
            throw InputError(path + ": the compressed voxel data is damaged (" +
                             (z.msg ? z.msg : "zlib error " + std::to_string(rc)) + ")");
    }
    if (limit > 0 && yielded < limit && !a.done())
        throw InputError(path + ": the voxel data ends early: compressed block " +
                         std::to_string(number) + " of " + std::to_string(parts) + " inflates to " +
                         std::to_string(yielded) + " bytes, its header says " +
                         std::to_string(limit));
}

void decodeText(PartReader& in, Assembler& a, const std::string& path) {
    std::string token;
    std::vector<unsigned char> buf(1 << 16);
    auto flushToken = [&] {
        if (token.empty())
            return;
        char* end = nullptr;
        const double v = std::strtod(token.c_str(), &end);
        if (end == token.c_str() || *end != '\0')
            throw InputError(path + ": the text voxel data holds \"" + token.substr(0, 40) +
                             "\", which is not a number");
        a.value(v);
        token.clear();
    };
    while (!a.done() && in.left() > 0) {
        const std::size_t got = in.read(buf.data(), buf.size());
        if (got == 0)
            break;
        for (std::size_t k = 0; k < got && !a.done(); ++k) {
            const char c = char(buf[k]);
            if (c == ' ' || c == '\n' || c == '\r' || c == '\t' || c == ',')
                flushToken();
            else if (token.size() < 64)
                token += c;
            else
                throw InputError(path + ": the text voxel data holds a token that is not a number");
        }
    }
    if (!a.done())
        flushToken();
}

}  // namespace

namespace {

// The voxel bytes the compressed parts inflate to, counted up to what the header declares.
ByteCounter inflatedBytes(const VoxelData& d, const std::string& path) {
    ByteCounter counter(d.bytes(), std::size_t(bytesOf(d.type)));
    InflateBuffers buffers;
    for (std::size_t n = 0; n < d.parts.size() && !counter.done(); ++n) {
        PartReader in(d.parts[n], 0);
        decodeCompressed(in, counter, d.parts[n], path, n + 1, d.parts.size(), buffers);
    }
    return counter;
}

// Whether the compressed data can yield what the header declares, decided before the image is
// allocated (io/VoxelData.h, checkVoxelParts).
void checkCompressedSize(const VoxelData& d, const std::string& path, std::uint64_t stored) {
    std::uint64_t skipped = 0;
    for (const VoxelPart& p : d.parts)
        skipped += p.skipDecoded;
    const std::uint64_t declaredBytes = d.bytes() + skipped;
    // A few bytes of every stream are its own headers.
    const double most = kMaxInflateRatio * double(stored) + 1024.0 * double(d.parts.size());
    if (double(declaredBytes) > most)
        throw InputError(path + ": the voxel data ends early: the header declares " + declared(d) +
                         (skipped > 0 ? " after " + std::to_string(skipped) + " bytes of header"
                                      : std::string()) +
                         ", but its " + std::to_string(stored) +
                         " bytes of compressed data can inflate to at most " +
                         std::to_string(std::uint64_t(most)) + " bytes (zlib packs at most " +
                         std::to_string(int(kMaxInflateRatio)) +
                         " bytes into one): the file is cut short or its header lies");
    if (d.bytes() < kCheckedInflateBytes ||
        double(declaredBytes) <= kCheckedInflateRatio * double(stored))
        return;
    const ByteCounter inflated = inflatedBytes(d, path);
    if (!inflated.done())
        throw InputError(path + ": the voxel data ends early: the header declares " + declared(d) +
                         ", the compressed data holds " +
                         std::to_string(d.bytes() - inflated.left()) + " bytes of it");
    // A stream of one value packs as tightly as zlib can: large images of it are bombs, and never
    // pictures.
    if (inflated.constant())
        throw InputError(path + ": all " + std::to_string(d.values()) + " values of its " +
                         voxelSize(d.dims) +
                         " are one and the same: the image is empty; there is nothing to show");
}

}  // namespace

void checkVoxelParts(const VoxelData& d, const std::string& path, bool sizes) {
    if (d.parts.empty())
        throw InputError(path + ": the header names no voxel data");
    std::uint64_t raw = 0, compressed = 0;
    bool allRaw = true, allCompressed = true;
    std::size_t missing = 0;
    std::string firstMissing, firstProblem;
    // The stored bytes of a part that holds `size` bytes from its start.
    auto storedIn = [](const VoxelPart& p, std::uint64_t size) {
        const std::uint64_t from = std::min(p.offset, size);
        return p.length ? std::min(p.length, size - from) : size - from;
    };
    for (const VoxelPart& p : d.parts) {
        const bool isRaw = p.encoding == VoxelPart::Encoding::Raw;
        const bool isCompressed = p.encoding == VoxelPart::Encoding::Compressed;
        allRaw = allRaw && isRaw;
        allCompressed = allCompressed && isCompressed;
        if (p.bytes) {
            (isRaw ? raw : compressed) += storedIn(p, p.bytes->size());
            continue;
        }
        std::uint64_t size = 0;
        if (missing > 0) {  // only counted now: the message names the first
            struct stat st {};
            if (::stat(p.file.c_str(), &st) != 0 || !S_ISREG(st.st_mode) ||
                ::access(p.file.c_str(), R_OK) != 0) {
                ++missing;
                continue;
            }
            size = std::uint64_t(st.st_size);
        } else {
            try {
                size = checkInputFile(p.file, "a data file of " + path);
            } catch (const InputError& e) {
                ++missing;
                firstProblem = e.what();
                continue;
            }
        }
        (isRaw ? raw : compressed) += storedIn(p, size);
    }
    if (missing > 0)
        throw InputError(missing == 1
                             ? firstProblem
                             : path + ": " + std::to_string(missing) + " of its " +
                                   std::to_string(d.parts.size()) +
                                   " data files cannot be read; the first: " + firstProblem);
    if (sizes && allRaw && raw < d.bytes())
        throw InputError(path + ": the voxel data is truncated: the header declares " +
                         declared(d) + ", the data holds " + std::to_string(raw) + " bytes");
    if (sizes && allCompressed)
        checkCompressedSize(d, path, compressed);
}

void decodeVoxels(const VoxelData& d, const std::string& path, const VoxelSink& sink,
                  const std::function<bool(double)>& progress) {
    Assembler a(d, sink, progress);
    std::optional<InflateBuffers> buffers;  // for compressed parts only
    for (const VoxelPart& part : d.parts) {
        if (a.done())
            break;
        PartReader in(part, a.bytesStillNeeded());
        switch (part.encoding) {
            case VoxelPart::Encoding::Raw:
                decodeRaw(in, a);
                break;
            case VoxelPart::Encoding::Compressed:
                if (!buffers)
                    buffers.emplace();
                decodeCompressed(in, a, part, path, std::size_t(&part - d.parts.data()) + 1,
                                 d.parts.size(), *buffers);
                break;
            case VoxelPart::Encoding::Text:
                decodeText(in, a, path);
                break;
        }
    }
    const std::size_t got = a.emitted();
    a.flush();
    if (got < d.values()) {
        const bool compressed = std::any_of(d.parts.begin(), d.parts.end(), [](const VoxelPart& p) {
            return p.encoding == VoxelPart::Encoding::Compressed;
        });
        throw InputError(path + ": the voxel data ends early: the header declares " + declared(d) +
                         ", the " + (compressed ? "compressed data holds " : "data holds ") +
                         std::to_string(got) + " values");
    }
}

std::string decompressedHead(const std::string& path, std::size_t n) {
    InputFile in(path, "");
    z_stream z{};
    if (inflateInit2(&z, 15 + 32) != Z_OK)
        throw InputError(path + ": cannot start decompressing the file");
    struct End {
        z_stream* z;
        ~End() { inflateEnd(z); }
    } end{&z};
    std::string out(n, '\0');
    std::vector<unsigned char> input(1 << 16);
    z.next_out = reinterpret_cast<Bytef*>(out.data());
    z.avail_out = uInt(n);
    while (z.avail_out > 0) {
        if (z.avail_in == 0) {
            z.avail_in = uInt(in.read(input.data(), input.size()));
            z.next_in = input.data();
            if (z.avail_in == 0)
                break;
        }
        const int rc = inflate(&z, Z_NO_FLUSH);
        if (rc == Z_STREAM_END)
            break;
        if (rc != Z_OK && rc != Z_BUF_ERROR)
            throw InputError(path +
                             ": is not gzip-compressed data, as its name says, or the compressed "
                             "data are damaged");
    }
    out.resize(n - z.avail_out);
    return out;
}

void Int16Converter::operator()(const double* values, std::size_t n, std::size_t first) {
    if (first + n > out_.size())
        throw InputError("more voxel values than the grid holds (internal error)");
    for (std::size_t k = 0; k < n; ++k) {
        const double v = values[k];
        if (!std::isfinite(v)) {
            if (nonFinite_++ == 0)
                firstNonFinite_ = first + k;
            out_[first + k] = 0;
            continue;
        }
        if (v < kVoxelMin - 0.5 || v >= kVoxelMax + 0.5) {
            if (clipped_++ == 0)
                lowest_ = highest_ = v;
            lowest_ = std::min(lowest_, v);
            highest_ = std::max(highest_, v);
        }
        out_[first + k] = roundedVoxel(v);
    }
}

std::string Int16Converter::finish(const std::string& path,
                                   const std::array<std::size_t, 3>& dims) const {
    if (nonFinite_ > 0)
        throw InputError(path + ": " + std::to_string(nonFinite_) + " voxel value" +
                         (nonFinite_ > 1 ? "s are" : " is") +
                         " not a number (NaN or infinite), the first at voxel " +
                         voxelIndexText(firstNonFinite_, dims) + "; such values cannot be shown");
    if (clipped_ == 0)
        return {};
    char range[96];
    std::snprintf(range, sizeof range, "%.6g to %.6g", lowest_, highest_);
    return path + ": " + std::to_string(clipped_) + " voxel value" + (clipped_ > 1 ? "s" : "") +
           " beyond the 16-bit range (" + range + ") clipped to -32768..32767";
}

}  // namespace clearview::io
