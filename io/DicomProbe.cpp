#include "io/DicomProbe.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cstring>
#include <vector>

#include <zlib.h>

namespace clearview::io {

std::string openFailure(const std::string& path, int error) {
    switch (error) {
        case EACCES:
        case EPERM:
            return "cannot be read: permission denied";
        case ENOENT:
            return "no such file";
        case ENOTDIR:
            return "a folder on its path is not a folder";
        case ELOOP:
            return "too many symbolic links on its path (a loop?)";
        case ENAMETOOLONG:
            if (path.size() >= PATH_MAX)
                return "the path is " + std::to_string(path.size()) +
                       " characters long, more than this system opens (" +
                       std::to_string(PATH_MAX - 1) + "): move the study to a shorter path";
            return "a name on its path is longer than this system allows (" +
                   std::to_string(NAME_MAX) + " characters)";
        default:
            return std::string("cannot be read (") + std::strerror(error) + ")";
    }
}

namespace {

constexpr uint32_t kUndefined = 0xFFFFFFFFu;
constexpr uint64_t kNoEnd = UINT64_MAX;
constexpr uint64_t kMaxElements = 4'000'000;   // an enhanced CT of thousands of frames holds ~10^5
constexpr uint64_t kMaxZeroPadding = 1 << 20;  // trailing zeros DCMTK tolerates and we accept
// DCMTK holds a deflated data set whole in memory while it parses (deflate is for reports, rarely
// for images): 1 GB, inflated here at about 1 GB a second.
constexpr uint64_t kMaxInflatedBytes = uint64_t(1) << 30;

// Reads through a 64 KB window with pread: element headers are small and mostly near each other,
// values are skipped without being read.
class Reader {
  public:
    Reader(int fd, uint64_t size) : fd_(fd), size_(size), buffer_(1 << 16) {}
    uint64_t size() const { return size_; }
    // false when fewer than n bytes remain, or on a read error (then error() is set).
    bool read(uint64_t at, std::size_t n, uint8_t* out) {
        if (at > size_ || size_ - at < n)
            return false;
        if (at < start_ || at + n > start_ + length_) {
            const ssize_t got = ::pread(fd_, buffer_.data(), buffer_.size(), off_t(at));
            if (got < 0) {
                error_ = errno;
                return false;
            }
            start_ = at;
            length_ = std::size_t(got);
            if (length_ < n)
                return false;
        }
        std::memcpy(out, buffer_.data() + (at - start_), n);
        return true;
    }
    int error() const { return error_; }

  private:
    int fd_;
    uint64_t size_;
    std::vector<uint8_t> buffer_;
    uint64_t start_ = 0;
    std::size_t length_ = 0;
    int error_ = 0;
};

bool isVr(const uint8_t* p, const char* list) {
    for (const char* v = list; *v; v += 3)
        if (p[0] == uint8_t(v[0]) && p[1] == uint8_t(v[1]))
            return true;
    return false;
}
const char* const kAllVrs =
    "AE AS AT CS DA DS DT FD FL IS LO LT OB OD OF OL OV OW PN SH SL SQ SS ST SV TM UC UI UL UN UR "
    "US UT UV ";
const char* const kLongVrs = "OB OD OF OL OV OW SQ SV UC UN UR UT UV ";

std::string hex4(unsigned v) {
    static const char* d = "0123456789ABCDEF";
    std::string s(4, '0');
    for (int i = 3; i >= 0; --i, v >>= 4)
        s[std::size_t(i)] = d[v & 15];
    return s;
}
std::string tagName(uint16_t g, uint16_t e) {
    return "(" + hex4(g) + "," + hex4(e) + ")";
}

std::string byteCount(uint64_t n) {
    auto tenths = [](uint64_t v, int shift) {
        const uint64_t t = (v * 10 + (uint64_t(1) << (shift - 1))) >> shift;
        return std::to_string(t / 10) + "." + std::to_string(t % 10);
    };
    if (n >= (uint64_t(1) << 30))
        return tenths(n, 30) + " GB";
    if (n >= (uint64_t(1) << 20))
        return tenths(n, 20) + " MB";
    return std::to_string(n) + " bytes";
}

struct Context {
    enum Type { Dataset, Sequence, Item, Fragments } type;
    uint64_t end;  // kNoEnd: undefined length, closed by a delimiter
};

class Walker {
  public:
    explicit Walker(Reader& in) : in_(in) {}

    DicomProbe run() {
        DicomProbe out;
        out.bytes = in_.size();
        uint8_t head[132] = {};
        const bool part10 = in_.read(0, 132, head) && std::memcmp(head + 128, "DICM", 4) == 0;
        uint64_t pos = part10 ? 132 : 0;
        uint8_t first[8] = {};
        if (!in_.read(pos, 8, first)) {
            if (part10)
                return damaged(out, "nothing follows the DICM marker");
            return notDicom(out);
        }
        if (u16le(first) == 0x0002) {
            std::string xfer;
            if (!meta(pos, xfer))
                return damaged(out, failure_);
            if (xfer == "1.2.840.10008.1.2")
                explicit_ = false;
            if (xfer == "1.2.840.10008.1.2.2")
                bigEndian_ = true;
            // A deflated data set is inflated here, counting, not kept: DCMTK would hold all of it.
            if (xfer == "1.2.840.10008.1.2.1.99" || xfer == "1.2.840.10008.1.2.4.95") {
                if (!inflatesWithin(pos, kMaxInflatedBytes))
                    return damaged(out, failure_);
                return dicom(out);
            }
        } else if (!part10) {
            // A raw data set (ACR-NEMA style, no preamble) starts with an element of group 0008.
            if (u16le(first) == 0x0008)
                bigEndian_ = false;
            else if (u16be(first) == 0x0008)
                bigEndian_ = true;
            else
                return notDicom(out);
            explicit_ = isVr(first + 4, kAllVrs);
        }
        if (pos == in_.size())
            return dicom(out);  // a meta header alone
        // As DCMTK does: the data set's own first element decides explicit or implicit VR.
        uint8_t start[8] = {};
        if (in_.read(pos, 8, start) && (start[0] | start[1] | start[2] | start[3]) != 0)
            explicit_ = isVr(start + 4, kAllVrs);
        const bool whole = dataset(pos);
        out.seriesUid = seriesUid_;
        out.studyUid = studyUid_;
        out.sopUid = sopUid_;
        if (!whole)
            return damaged(out, failure_);
        return dicom(out);
    }

  private:
    uint16_t u16le(const uint8_t* p) const { return uint16_t(p[0] | p[1] << 8); }
    uint16_t u16be(const uint8_t* p) const { return uint16_t(p[1] | p[0] << 8); }
    uint16_t u16(const uint8_t* p) const { return bigEndian_ ? u16be(p) : u16le(p); }
    uint32_t u32le(const uint8_t* p) const {
        return uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24;
    }
    uint32_t u32(const uint8_t* p) const {
        return bigEndian_ ? uint32_t(p[3]) | uint32_t(p[2]) << 8 | uint32_t(p[1]) << 16 |
                                uint32_t(p[0]) << 24
                          : u32le(p);
    }

    DicomProbe dicom(DicomProbe out) {
        out.kind = DicomProbe::Kind::Dicom;
        return out;
    }
    DicomProbe notDicom(DicomProbe out) {
        out.kind = DicomProbe::Kind::NotDicom;
        out.reason = "not DICOM";
        return out;
    }
    DicomProbe damaged(DicomProbe out, const std::string& why) {
        out.kind = DicomProbe::Kind::Damaged;
        out.reason = why;
        return out;
    }
    bool fail(const std::string& why) {
        failure_ = why;
        return false;
    }
    bool cutShort(uint64_t at) {
        return fail(in_.error() ? std::string("cannot be read (") + std::strerror(in_.error()) + ")"
                                : "cut short at byte " + std::to_string(at) + " of " +
                                      std::to_string(in_.size()));
    }

    // Whether the raw deflate stream from `pos` inflates to at most `limit` bytes.
    bool inflatesWithin(uint64_t pos, uint64_t limit) {
        z_stream z{};
        if (inflateInit2(&z, -MAX_WBITS) != Z_OK)
            return fail("its deflated data set cannot be read");
        std::vector<uint8_t> in(1 << 16), outBuffer(1 << 18);
        uint64_t inflated = 0;
        int status = Z_OK;
        while (status != Z_STREAM_END) {
            if (z.avail_in == 0) {
                const std::size_t n = std::size_t(std::min<uint64_t>(in.size(), in_.size() - pos));
                if (n == 0 || !in_.read(pos, n, in.data()))
                    break;
                pos += n;
                z.next_in = in.data();
                z.avail_in = unsigned(n);
            }
            z.next_out = outBuffer.data();
            z.avail_out = unsigned(outBuffer.size());
            status = inflate(&z, Z_NO_FLUSH);
            if (status != Z_OK && status != Z_STREAM_END)
                break;
            inflated += outBuffer.size() - z.avail_out;
            if (inflated > limit) {
                inflateEnd(&z);
                return fail("its deflated data set inflates to more than " + byteCount(limit) +
                            " (a compression bomb, or not an image this program holds)");
            }
        }
        inflateEnd(&z);
        return true;  // damage in the stream itself is DCMTK's to report
    }

    // The file meta information: explicit VR little endian elements of group 0002.
    bool meta(uint64_t& pos, std::string& xfer) {
        uint32_t last = 0;
        for (;;) {
            uint8_t h[12];
            if (!in_.read(pos, 8, h) || u16le(h) != 0x0002)
                return true;
            const uint32_t tag = uint32_t(u16le(h)) << 16 | u16le(h + 2);
            if (tag <= last && last != 0)
                return fail("its file meta information is out of order at byte " +
                            std::to_string(pos));
            last = tag;
            uint64_t length = u16le(h + 6), header = 8;
            if (!isVr(h + 4, kAllVrs))
                return fail("its file meta information is damaged at byte " + std::to_string(pos));
            if (isVr(h + 4, kLongVrs)) {
                if (!in_.read(pos, 12, h))
                    return cutShort(pos);
                length = u32le(h + 8);
                header = 12;
            }
            if (length == kUndefined || length > in_.size() - pos - header)
                return fail("its file meta information element " + tagName(u16le(h), u16le(h + 2)) +
                            " runs past the end of the file");
            if (tag == 0x00020010 && length <= 64) {
                std::string v(std::size_t(length), '\0');
                if (!in_.read(pos + header, std::size_t(length),
                              reinterpret_cast<uint8_t*>(v.data())))
                    return cutShort(pos);
                while (!v.empty() && (v.back() == '\0' || v.back() == ' '))
                    v.pop_back();
                xfer = v;
            }
            pos += header + length;
        }
    }

    // Trailing zeros after the last element: padding some writers leave, up to a point.
    bool zerosToTheEnd(uint64_t pos) {
        const uint64_t rest = in_.size() - pos;
        if (rest > kMaxZeroPadding)
            return false;
        uint8_t chunk[4096];
        for (uint64_t at = pos; at < in_.size();) {
            const std::size_t n = std::size_t(std::min<uint64_t>(sizeof chunk, in_.size() - at));
            if (!in_.read(at, n, chunk))
                return false;
            if (std::any_of(chunk, chunk + n, [](uint8_t b) { return b != 0; }))
                return false;
            at += n;
        }
        return true;
    }

    bool dataset(uint64_t pos) {
        std::vector<Context> stack{{Context::Dataset, kNoEnd}};
        uint32_t lastTopTag = 0;
        bool anyTop = false;
        while (true) {
            Context& ctx = stack.back();
            if (ctx.end != kNoEnd && pos == ctx.end) {
                stack.pop_back();
                continue;
            }
            const uint64_t limit = std::min(ctx.end == kNoEnd ? in_.size() : ctx.end, in_.size());
            if (pos == in_.size()) {
                // Within a sequence of undefined length the delimiters are missing: DCMTK decides.
                return true;
            }
            if (limit - pos < 8) {
                if (stack.size() == 1 && anyTop && zerosToTheEnd(pos))
                    return true;
                return stack.size() == 1
                           ? fail("ends in " + std::to_string(in_.size() - pos) + " stray bytes")
                           : cutShort(pos);
            }
            if (++elements_ > kMaxElements)
                return fail("more than " + std::to_string(kMaxElements) +
                            " data elements: not an image file");
            uint8_t h[12];
            if (!in_.read(pos, 8, h))
                return cutShort(pos);
            const uint16_t group = u16(h), element = u16(h + 2);
            const uint32_t tag = uint32_t(group) << 16 | element;
            if (group == 0xFFFE) {
                const uint32_t length = u32(h + 4);
                pos += 8;
                if (element == 0xE000) {
                    if (ctx.type == Context::Fragments) {
                        if (length == kUndefined || length > limit - pos)
                            return fail("a pixel data fragment at byte " + std::to_string(pos - 8) +
                                        " runs past the end of the file");
                        pos += length;
                    } else if (ctx.type == Context::Sequence) {
                        if (length == kUndefined)
                            stack.push_back({Context::Item, kNoEnd});
                        else if (length > limit - pos)
                            return fail("a sequence item at byte " + std::to_string(pos - 8) +
                                        " runs past the end of its sequence");
                        else
                            stack.push_back({Context::Item, pos + length});
                    } else {
                        return fail("a sequence item outside any sequence at byte " +
                                    std::to_string(pos - 8));
                    }
                } else if (ctx.end == kNoEnd &&
                           ((element == 0xE00D && ctx.type == Context::Item) ||
                            (element == 0xE0DD &&
                             (ctx.type == Context::Sequence || ctx.type == Context::Fragments)))) {
                    stack.pop_back();  // an item, a sequence or the fragments end where the
                                       // delimiter says
                } else if (element == 0xE0DD && ctx.type == Context::Item && ctx.end == kNoEnd &&
                           stack.size() > 2 && stack[stack.size() - 2].end == kNoEnd) {
                    stack.resize(stack.size() -
                                 2);  // an item left open by its writer: DCMTK closes both
                } else {
                    return fail("a misplaced delimiter " + tagName(group, element) + " at byte " +
                                std::to_string(pos - 8));
                }
                continue;
            }
            if (ctx.type == Context::Sequence || ctx.type == Context::Fragments)
                return fail("element " + tagName(group, element) + " at byte " +
                            std::to_string(pos) + " where a sequence item belongs");
            const bool top = stack.size() == 1;
            if (top) {
                if (anyTop && tag <= lastTopTag) {
                    if (tag == 0 && zerosToTheEnd(pos))
                        return true;
                    if (tag == 0)
                        return fail("its last data element is followed by " +
                                    byteCount(in_.size() - pos) + " of zeros");
                    return fail("its data elements are out of order at byte " +
                                std::to_string(pos) + " (" + tagName(group, element) + " after " +
                                tagName(uint16_t(lastTopTag >> 16), uint16_t(lastTopTag)) +
                                "): the rest of the file is not DICOM");
                }
                if (tag == 0)
                    return fail("holds only zeros where its data set belongs");
                lastTopTag = tag;
                anyTop = true;
            }
            uint64_t length, header;
            bool sequence = false;
            if (explicit_) {
                if (!isVr(h + 4, kAllVrs)) {
                    if (h[4] >= 'A' && h[4] <= 'Z' && h[5] >= 'A' && h[5] <= 'Z')
                        return true;  // a VR of a later edition: DCMTK decides
                    return fail("no DICOM data element at byte " + std::to_string(pos) +
                                " (element " + tagName(group, element) + ")");
                }
                sequence = isVr(h + 4, "SQ ");
                if (isVr(h + 4, kLongVrs)) {
                    if (!in_.read(pos, 12, h))
                        return cutShort(pos);
                    length = u32(h + 8);
                    header = 12;
                } else {
                    length = u16(h + 6);
                    header = 8;
                }
                if (length == kUndefined && isVr(h + 4, "UN "))
                    return true;  // implicit VR inside: DCMTK decides
                if (length == kUndefined && !sequence &&
                    !(tag == 0x7FE00010 && isVr(h + 4, "OB OW ")))
                    return fail("element " + tagName(group, element) + " at byte " +
                                std::to_string(pos) + " has no length");
            } else {
                length = u32(h + 4);
                header = 8;
            }
            pos += header;
            std::string* uid = !top || length > 64 ? nullptr
                               : tag == 0x0020000E ? &seriesUid_
                               : tag == 0x0020000D ? &studyUid_
                               : tag == 0x00080018 ? &sopUid_
                                                   : nullptr;
            if (uid) {
                std::string v(std::size_t(length), '\0');
                if (in_.read(pos, std::size_t(length), reinterpret_cast<uint8_t*>(v.data()))) {
                    while (!v.empty() && (v.back() == '\0' || v.back() == ' '))
                        v.pop_back();
                    *uid = v;
                }
            }
            if (length == kUndefined) {
                stack.push_back(
                    {tag == 0x7FE00010 ? Context::Fragments : Context::Sequence, kNoEnd});
                continue;
            }
            if (length > limit - pos)
                return fail("element " + tagName(group, element) + " at byte " +
                            std::to_string(pos - header) + " declares " + byteCount(length) +
                            " where " + byteCount(limit - pos) +
                            " remain: the file is cut short or damaged");
            if (sequence)
                stack.push_back({Context::Sequence, pos + length});
            else
                pos += length;
        }
    }

    Reader& in_;
    bool explicit_ = true, bigEndian_ = false;
    uint64_t elements_ = 0;
    std::string seriesUid_, studyUid_, sopUid_, failure_;
};

}  // namespace

DicomProbe probeDicomFile(const std::string& path) {
    DicomProbe out;
    struct stat st {};
    if (::stat(path.c_str(), &st) != 0) {
        out.kind = DicomProbe::Kind::Unreadable;
        out.reason = openFailure(path, errno);
        return out;
    }
    if (!S_ISREG(st.st_mode)) {
        out.kind = DicomProbe::Kind::NotRegular;
        out.reason = S_ISFIFO(st.st_mode) ? "a FIFO (named pipe), not a file: not read"
                     : S_ISCHR(st.st_mode) || S_ISBLK(st.st_mode) ? "a device, not a file: not read"
                     : S_ISSOCK(st.st_mode)                       ? "a socket, not a file: not read"
                     : S_ISDIR(st.st_mode)                        ? "a folder, not a file"
                                                                  : "not a regular file: not read";
        return out;
    }
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NOCTTY | O_NONBLOCK);
    if (fd < 0) {
        out.kind = DicomProbe::Kind::Unreadable;
        out.reason = openFailure(path, errno);
        return out;
    }
    // The name may have been swapped for a FIFO since stat(): O_NONBLOCK kept open() from waiting.
    if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
        ::close(fd);
        out.kind = DicomProbe::Kind::NotRegular;
        out.reason = "not a regular file: not read";
        return out;
    }
    Reader reader(fd, uint64_t(st.st_size));
    out = Walker(reader).run();
    ::close(fd);
    return out;
}

}  // namespace clearview::io
