// The hostile corpus (tests/support/HostileCorpus.h): the byte builders, and each group's inputs
// with their expected outcomes.
#include "support/HostileCorpus.h"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <set>
#include <tuple>

#include "app/common/TransferFunctions.h"
#include "core/BoundedFile.h"
#include "core/Error.h"
#include "io/LabelValues.h"
#include "io/MeshReader.h"
#include "io/VolumeReaders.h"
#include "io/VoxelData.h"
#include "support/ImageCompare.h"

#include <zlib.h>

namespace clearview::test::hostile {

namespace fs = std::filesystem;

namespace {

// ---- making the corpus ----

template <typename T>
std::string bytesOf(const std::vector<T>& v, bool bigEndian = false) {
    std::string out;
    for (T x : v) {
        char b[sizeof(T)];
        std::memcpy(b, &x, sizeof(T));
        if (bigEndian)
            std::reverse(b, b + sizeof(T));
        out.append(b, sizeof(T));
    }
    return out;
}
template <typename T>
std::string bytesOf(T x, bool bigEndian = false) {
    return bytesOf(std::vector<T>{x}, bigEndian);
}

uint32_t crc32(const std::string& s) {
    uint32_t c = 0xffffffffu;
    for (unsigned char b : s) {
        c ^= b;
        for (int k = 0; k < 8; ++k)
            c = (c >> 1) ^ (0xedb88320u & (0u - (c & 1u)));
    }
    return c ^ 0xffffffffu;
}

// Deflate "stored" blocks: valid compressed data without a compressor.
std::string deflateStored(const std::string& data) {
    std::string out;
    std::size_t pos = 0;
    do {
        const std::size_t n = std::min<std::size_t>(65535, data.size() - pos);
        const bool last = pos + n == data.size();
        out += char(last ? 1 : 0);
        out += bytesOf(uint16_t(n));
        out += bytesOf(uint16_t(~uint16_t(n)));
        out.append(data, pos, n);
        pos += n;
    } while (pos < data.size());
    return out;
}

std::string gzipped(const std::string& data) {
    std::string out("\x1f\x8b\x08\x00\x00\x00\x00\x00\x00\x03", 10);
    out += deflateStored(data);
    out += bytesOf(crc32(data));
    out += bytesOf(uint32_t(data.size()));
    return out;
}

std::string zlibbed(const std::string& data) {
    uint32_t a = 1, b = 0;
    for (unsigned char c : data) {
        a = (a + c) % 65521;
        b = (b + a) % 65521;
    }
    return std::string("\x78\x01", 2) + deflateStored(data) + bytesOf((b << 16) | a, true);
}

struct Nifti {
    std::array<int16_t, 8> dim{3, 4, 4, 4, 1, 1, 1, 1};
    int16_t datatype = 4, bitpix = 16;
    std::array<float, 8> pixdim{1, 1, 1, 1, 1, 1, 1, 1};
    float voxOffset = 352, slope = 1, inter = 0;
    int16_t qformCode = 0, sformCode = 1;
    std::array<float, 6> quatern{0, 0, 0, 0, 0, 0};  // b c d, offset x y z
    std::array<float, 12> srow{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0};
    std::string magic{"n+1\0", 4};
    int32_t sizeofHdr = 348;
    bool bigEndian = false;
    std::string data;  // after the 352 bytes of header and extension flag

    std::string bytes() const {
        std::string h(352, '\0');
        auto put = [&](std::size_t at, const std::string& b) { h.replace(at, b.size(), b); };
        const bool be = bigEndian;
        put(0, bytesOf(sizeofHdr, be));
        for (int i = 0; i < 8; ++i)
            put(40 + 2 * std::size_t(i), bytesOf(dim[std::size_t(i)], be));
        put(70, bytesOf(datatype, be));
        put(72, bytesOf(bitpix, be));
        for (int i = 0; i < 8; ++i)
            put(76 + 4 * std::size_t(i), bytesOf(pixdim[std::size_t(i)], be));
        put(108, bytesOf(voxOffset, be));
        put(112, bytesOf(slope, be));
        put(116, bytesOf(inter, be));
        h[123] = 2;  // millimetres
        put(252, bytesOf(qformCode, be));
        put(254, bytesOf(sformCode, be));
        for (int i = 0; i < 6; ++i)
            put(256 + 4 * std::size_t(i), bytesOf(quatern[std::size_t(i)], be));
        for (int i = 0; i < 12; ++i)
            put(280 + 4 * std::size_t(i), bytesOf(srow[std::size_t(i)], be));
        put(344, magic);
        return h + data;
    }
};

std::string int16s(std::size_t n, int16_t base = 0) {
    std::vector<int16_t> v(n);
    for (std::size_t i = 0; i < n; ++i)
        v[i] = int16_t(base + int16_t(i % 100));
    return bytesOf(v);
}

std::string nrrd(const std::string& type, const std::string& sizes, const std::string& extra,
                 const std::string& data, const std::string& encoding = "raw") {
    return "NRRD0004\ntype: " + type + "\ndimension: 3\nsizes: " + sizes +
           "\nencoding: " + encoding + "\nendian: little\n" + extra + "\n" + data;
}

std::string mha(const std::string& fields, const std::string& dataFile = "LOCAL") {
    return "ObjectType = Image\n" + fields + "ElementDataFile = " + dataFile + "\n";
}

// A .vti with one point-data array: `arrayTag` holds its attributes and the text between the tags.
std::string vti(const std::string& extent, const std::string& arrayAttrs, const std::string& inner,
                const std::string& fileAttrs = "", const std::string& appended = "") {
    std::string s =
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"ImageData\" version=\"1.0\" "
        "byte_order=\"LittleEndian\" "
        "header_type=\"UInt64\"" +
        fileAttrs + ">\n  <ImageData WholeExtent=\"" + extent +
        "\" Origin=\"0 0 0\" Spacing=\"1 1 1\">\n    <Piece Extent=\"" + extent +
        "\">\n      <PointData Scalars=\"v\">\n        <DataArray Name=\"v\" " + arrayAttrs + ">" +
        inner + "</DataArray>\n      </PointData>\n    </Piece>\n  </ImageData>\n";
    if (!appended.empty())
        s += "  <AppendedData encoding=\"raw\">\n   _" + appended + "\n  </AppendedData>\n";
    return s + "</VTKFile>\n";
}

// ---- real compression, and the shared data as bytes ----

// `data` then `zeros` zero bytes through zlib's deflate at its best (gzip framing, or zlib's), the
// zeros fed a megabyte at a time.
std::string compressed(const std::string& data, bool gzip, std::size_t zeros = 0) {
    z_stream z{};
    EXPECT_EQ(deflateInit2(&z, 9, Z_DEFLATED, gzip ? 31 : 15, 9, Z_DEFAULT_STRATEGY), Z_OK);
    std::string out;
    std::vector<unsigned char> buffer(1 << 20);
    auto pump = [&](const char* p, std::size_t n, int flush) {
        z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(p));
        z.avail_in = uInt(n);
        do {
            z.next_out = buffer.data();
            z.avail_out = uInt(buffer.size());
            deflate(&z, flush);
            out.append(reinterpret_cast<const char*>(buffer.data()), buffer.size() - z.avail_out);
        } while (z.avail_out == 0);
    };
    pump(data.data(), data.size(), Z_NO_FLUSH);
    const std::string zero(1 << 20, '\0');
    for (std::size_t left = zeros; left > 0;) {
        const std::size_t n = std::min(left, zero.size());
        pump(zero.data(), n, Z_NO_FLUSH);
        left -= n;
    }
    pump(nullptr, 0, Z_FINISH);
    deflateEnd(&z);
    return out;
}

std::string sharedBytes(const std::string& relative) {
    std::ifstream in(test::sharedData(relative), std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// A shared .nii.gz decompressed (header and voxels).
std::string sharedNifti(const std::string& relative) {
    return io::decompressedHead(test::sharedData(relative), std::size_t(256) << 20);
}

template <typename T>
void put(std::string& b, std::size_t at, T v) {
    std::memcpy(b.data() + at, &v, sizeof v);
}

// `text` with its first `from` replaced by `to` (the test fails when there is none).
std::string replaced(std::string text, const std::string& from, const std::string& to) {
    const std::size_t at = text.find(from);
    EXPECT_NE(at, std::string::npos) << "\"" << from << "\" is not in the shared file";
    if (at != std::string::npos)
        text.replace(at, from.size(), to);
    return text;
}

// A MetaImage header's line for `key` taken out.
std::string withoutLine(const std::string& text, const std::string& key) {
    const std::size_t at = text.find(key);
    EXPECT_NE(at, std::string::npos) << key << " is not in the shared file";
    if (at == std::string::npos)
        return text;
    return text.substr(0, at) + text.substr(text.find('\n', at) + 1);
}

bool saysOrientationUnknown(const std::vector<std::string>& warnings) {
    return std::any_of(warnings.begin(), warnings.end(), [](const std::string& w) {
        return w.rfind("orientation unknown: assumed ", 0) == 0;
    });
}

}  // namespace

Tally::~Tally() {
    std::printf(
        "[corpus] %s: %d inputs, %d refused as expected, %d accepted (%d with the expected "
        "warning)\n",
        group.c_str(), refused + accepted, refused, accepted, warned);
}

fs::path Corpus::file(const std::string& name, const std::string& bytes) {
    fs::path p = dir / name;
    fs::create_directories(p.parent_path());
    std::ofstream(p, std::ios::binary) << bytes;
    return p;
}

fs::path Corpus::fifo(const std::string& name) {
    fs::path p = dir / name;
    EXPECT_EQ(::mkfifo(p.c_str(), 0600), 0);
    return p;
}

fs::path Corpus::link(const std::string& name, const std::string& target) {
    fs::path p = dir / name;
    fs::create_symlink(target, p);
    return p;
}

Call Corpus::volume(const fs::path& p, std::size_t budget) {
    return {Reader::Volume, p, budget, [=] { io::readVolumeFile(p.string(), {}, budget); }};
}

Call Corpus::labels(const fs::path& p, std::size_t budget) {
    return {Reader::Labels, p, budget, [=] { io::readLabelMap(p.string(), {}, budget); }};
}

Call Corpus::mesh(const fs::path& p) {
    return {Reader::Mesh, p, 0, [=] { io::readMesh(p.string()); }};
}

// ---- 1. meshes ----

void Corpus::meshes() {
    Tally t{"meshes"};
    const std::string tri = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
    auto obj = [&](const std::string& name, const std::string& faces) {
        return file(name, tri + faces);
    };
    refused(t, obj("past-end.obj", "f 1 2 4\n"), mesh(dir / "past-end.obj"),
            {"vertex number 4", "beyond"});
    refused(t, obj("zero.obj", "f 0 1 2\n"), mesh(dir / "zero.obj"), {"vertex number 0"});
    refused(t, obj("negative.obj", "f -1 -2 -5\n"), mesh(dir / "negative.obj"),
            {"-5", "before the first vertex"});
    refused(t, obj("index-1e20.obj", "f 1 2 1e20\n"), mesh(dir / "index-1e20.obj"),
            {"1e20", "not a vertex number"});
    refused(t, obj("huge.obj", "f 1 2 99999999999999\n"), mesh(dir / "huge.obj"),
            {"99999999999999"});
    refused(t, obj("slashes.obj", "f 1/1/1 2/2/2 9/9/9\n"), mesh(dir / "slashes.obj"),
            {"vertex number 9"});
    refused(t, obj("two-corners.obj", "f 1 2\n"), mesh(dir / "two-corners.obj"), {"2 corners"});
    refused(t, file("nan.obj", "v nan 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"), mesh(dir / "nan.obj"),
            {"not a finite point"});
    refused(t, file("inf.obj", "v 1e999 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"), mesh(dir / "inf.obj"),
            {"not a finite point"});
    refused(t, file("no-faces.obj", tri), mesh(dir / "no-faces.obj"), {"no triangles"});
    refused(t,
            file("binary.obj", std::string("\x7f"
                                           "ELF\x02\x01\x01",
                                           7) +
                                   std::string(100, '\0')),
            mesh(dir / "binary.obj"), {"not an OBJ file"});
    accepted(t, obj("relative.obj", "f -3 -2 -1\n"), [&] {
        EXPECT_EQ(io::readMesh((dir / "relative.obj").string()).triangles.size(), 1u);
        return std::vector<std::string>{};
    });
    accepted(t, file("forward.obj", "f 1 2 4 3\n" + tri + "v 1 1 0\n"), [&] {
        EXPECT_EQ(io::readMesh((dir / "forward.obj").string()).triangles.size(), 2u)
            << "a quad is two triangles";
        return std::vector<std::string>{};
    });

    const std::string plyHead =
        "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty "
        "float z\n"
        "element face 1\nproperty list uchar int vertex_indices\nend_header\n";
    refused(t, file("past-end.ply", plyHead + "0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n"),
            mesh(dir / "past-end.ply"), {"vertex 3", "beyond"});
    refused(t, file("negative.ply", plyHead + "0 0 0\n1 0 0\n0 1 0\n3 0 1 -1\n"),
            mesh(dir / "negative.ply"), {"vertex -1", "does not exist"});
    refused(t, file("nan.ply", plyHead + "0 0 nan\n1 0 0\n0 1 0\n3 0 1 2\n"), mesh(dir / "nan.ply"),
            {"not a finite point"});
    refused(t,
            file("no-body.ply",
                 "ply\nformat binary_little_endian 1.0\nelement vertex 8\nproperty float x\n"
                 "property float y\nproperty float z\nelement face 12\n"
                 "property list uchar int vertex_indices\nend_header\n"),
            mesh(dir / "no-body.ply"), {"cut short"});
    refused(t, file("no-end-header.ply", "ply\nformat ascii 1.0\nelement vertex 3\n"),
            mesh(dir / "no-end-header.ply"), {"end_header"});
    refused(
        t,
        file("huge-count.ply",
             "ply\nformat binary_little_endian 1.0\nelement vertex 4000000000\nproperty float x\n"
             "property float y\nproperty float z\nend_header\n" +
                 std::string(36, '\0')),
        mesh(dir / "huge-count.ply"), {"4000000000", "more than the file"});
    {
        // A binary face list that claims 255 corners but has 3.
        std::string b =
            "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty "
            "float y\n"
            "property float z\nelement face 1\nproperty list uchar int "
            "vertex_indices\nend_header\n";
        b += bytesOf(std::vector<float>{0, 0, 0, 1, 0, 0, 0, 1, 0});
        b += char(255) + bytesOf(std::vector<int32_t>{0, 1, 2});
        refused(t, file("lying-count.ply", b), mesh(dir / "lying-count.ply"), {"cut short"});
        std::string ok =
            b.substr(0, b.size() - 13) + char(3) + bytesOf(std::vector<int32_t>{0, 1, 2});
        accepted(t, file("binary.ply", ok), [&] {
            EXPECT_EQ(io::readMesh((dir / "binary.ply").string()).triangles.size(), 1u);
            return std::vector<std::string>{};
        });
        std::string big =
            "ply\nformat binary_big_endian 1.0\nelement vertex 3\nproperty double x\nproperty "
            "double y\n"
            "property double z\nelement face 1\nproperty list uchar uint "
            "vertex_indices\nend_header\n";
        big += bytesOf(std::vector<double>{0, 0, 0, 2, 0, 0, 0, 2, 0}, true);
        big += char(3) + bytesOf(std::vector<uint32_t>{0, 1, 2}, true);
        accepted(t, file("big-endian.ply", big), [&] {
            const Mesh m = io::readMesh((dir / "big-endian.ply").string());
            EXPECT_EQ(m.triangles.size(), 1u);
            EXPECT_DOUBLE_EQ(m.vertices[1].x, 2.0);
            return std::vector<std::string>{};
        });
    }

    auto stlTriangle = [](float x) {
        std::string s(12, '\0');  // normal
        s += bytesOf(std::vector<float>{x, 0, 0, x + 1, 0, 0, x, 1, 0});
        return s + std::string(2, '\0');
    };
    std::string stl = std::string(80, ' ') + bytesOf(uint32_t(10));
    for (int i = 0; i < 3; ++i)
        stl += stlTriangle(float(i));
    refused(t, file("truncated.stl", stl), mesh(dir / "truncated.stl"),
            {"10 triangles", "cut short"});
    {
        std::string two =
            std::string(80, ' ') + bytesOf(uint32_t(2)) + stlTriangle(0) + stlTriangle(1);
        accepted(t, file("binary.stl", two), [&] {
            const Mesh m = io::readMesh((dir / "binary.stl").string());
            EXPECT_EQ(m.triangles.size(), 2u);
            EXPECT_EQ(m.vertices.size(), 5u) << "the shared corner is merged";
            return std::vector<std::string>{};
        });
        std::string nan = std::string(80, ' ') + bytesOf(uint32_t(1)) + std::string(12, '\0') +
                          bytesOf(std::vector<float>{std::nanf(""), 0, 0, 1, 0, 0, 0, 1, 0}) +
                          std::string(2, '\0');
        refused(t, file("nan.stl", nan), mesh(dir / "nan.stl"), {"not a finite point"});
    }
    const std::string facet =
        "facet normal 0 0 1\n outer loop\n  vertex 0 0 0\n  vertex 1 0 0\n  vertex 0 1 0\n "
        "endloop\nendfacet\n";
    refused(t, file("text-cut.stl", "solid x\n" + facet + facet.substr(0, 50)),
            mesh(dir / "text-cut.stl"), {"cut short"});
    refused(t, file("text-no-end.stl", "solid x\n" + facet), mesh(dir / "text-no-end.stl"),
            {"endsolid"});
    refused(t, file("empty.stl", ""), mesh(dir / "empty.stl"), {"not an STL file"});
    accepted(t, file("text.stl", "solid x\n" + facet + "endsolid x\n"), [&] {
        EXPECT_EQ(io::readMesh((dir / "text.stl").string()).triangles.size(), 1u);
        return std::vector<std::string>{};
    });
    refused(t, fifo("pipe.stl"), mesh(dir / "pipe.stl"), {"named pipe"});
    refused(t, link("zero.ply", "/dev/zero"), mesh(dir / "zero.ply"), {"device"});
    fs::create_directories(dir / "folder.stl");
    refused(t, dir / "folder.stl", mesh(dir / "folder.stl"), {"folder"});
}

// ---- 2. one bounded reader: regular files only, data files only beside their header ----

void Corpus::boundedReading() {
    Tally t{"bounded reading"};
    refused(t, fifo("pipe.nii"), volume(dir / "pipe.nii"), {"named pipe"});
    refused(t, fifo("pipe.nrrd"), volume(dir / "pipe.nrrd"), {"named pipe"});
    refused(t, link("zero.nii.gz", "/dev/zero"), volume(dir / "zero.nii.gz"), {"device"});
    refused(t, link("zero.mha", "/dev/zero"), volume(dir / "zero.mha"), {"device"});
    refused(t, fifo("pipe-labels.nrrd"), labels(dir / "pipe-labels.nrrd"), {"named pipe"});
    refused(t, dir / "missing.nii.gz", volume(dir / "missing.nii.gz"), {"no such file"});
    fs::create_directories(dir / "folder.nii");
    refused(t, dir / "folder.nii", volume(dir / "folder.nii"), {"folder"});

    LabelMap map;
    map.segments.push_back(Segment{1, "label 1", {}});
    auto names = [&](const fs::path& p) {
        return [=]() mutable { io::applyLabelNames(map, p.string()); };
    };
    refused(t, fifo("pipe.tsv"), names(dir / "pipe.tsv"), {"named pipe"});
    refused(t, link("zero.tsv", "/dev/zero"), names(dir / "zero.tsv"), {"device"});
    {
        const fs::path big = dir / "big.tsv";
        std::ofstream(big) << "label\tname\n";
        fs::resize_file(big, 20u << 20);  // sparse: 20 MB of zeros
        refused(t, big, names(big), {"20 MB", "more than"});
    }
    // Transfer functions (and the session and preset files) go through the same reader.
    auto tf = [&](const fs::path& p) { return [=] { app::transferFunctionNamed(p.string()); }; };
    refused(t, fifo("tf.json"), tf(dir / "tf.json"), {"named pipe"});
    refused(t, link("tf-zero.json", "/dev/zero"), tf(dir / "tf-zero.json"), {"device"});
    accepted(t,
             file("tf-own.json",
                  "{\"name\": \"mine\", \"points\": [{\"hu\": 100, \"rgb\": [1, 0, 0], "
                  "\"opacity\": 0.5}]}"),
             [&] {
                 EXPECT_EQ(app::transferFunctionNamed((dir / "tf-own.json").string()).name, "mine");
                 return std::vector<std::string>{};
             });
    {
        const std::string longName(5000, 'a');
        auto text = [&](const fs::path& p) {
            return [=] { readWholeFile(p.string(), "a session", kMaxTextFileBytes); };
        };
        refused(t, dir / longName, text(dir / longName), {"longer than the system allows"});
    }

    const std::string body = int16s(8);
    auto detached = [&](const std::string& name, const std::string& dataFile) {
        return file(name,
                    "NRRD0004\ntype: short\ndimension: 3\nsizes: 2 2 2\nencoding: raw\nendian: "
                    "little\ndata file: " +
                        dataFile + "\n");
    };
    refused(t, detached("dev-zero.nhdr", "/dev/zero"), volume(dir / "dev-zero.nhdr"),
            {"/dev/zero", "outside the header's folder"});
    refused(t, detached("passwd.nhdr", "/etc/passwd"), volume(dir / "passwd.nhdr"),
            {"/etc/passwd", "outside"});
    file("../outside.raw", body);
    refused(t, detached("escape.nhdr", "../outside.raw"), volume(dir / "escape.nhdr"), {"outside"});
    link("sneaky.raw", "/dev/zero");
    refused(t, detached("sneaky.nhdr", "sneaky.raw"), volume(dir / "sneaky.nhdr"),
            {"sneaky.raw", "outside"});
    fifo("pipe.raw");
    refused(t, detached("pipe-data.nhdr", "pipe.raw"), volume(dir / "pipe-data.nhdr"),
            {"named pipe"});
    refused(t, detached("absent.nhdr", "absent.raw"), volume(dir / "absent.nhdr"),
            {"absent.raw", "no such file"});
    file("a.raw", int16s(4));
    file("c.raw", int16s(4));
    refused(
        t,
        file("list.nhdr",
             "NRRD0004\ntype: short\ndimension: 3\nsizes: 2 2 3\nencoding: raw\nendian: little\n"
             "data file: LIST\na.raw\nb.raw\nc.raw\n"),
        volume(dir / "list.nhdr"), {"b.raw", "no such file"});
    file("sub/slices.raw", body);
    accepted(t, detached("below.nhdr", "sub/slices.raw"),
             [&] { return io::readVolumeFile((dir / "below.nhdr").string()).warnings; });

    const std::string fields =
        "NDims = 3\nDimSize = 2 2 2\nElementType = MET_SHORT\nElementSpacing = 1 1 1\n";
    refused(t, file("passwd.mhd", mha(fields, "/etc/passwd")), volume(dir / "passwd.mhd"),
            {"/etc/passwd", "outside"});
    refused(t, file("pipe.mhd", mha(fields, "pipe.raw")), volume(dir / "pipe.mhd"), {"named pipe"});
    refused(t,
            file("many.mhd", mha("NDims = 3\nDimSize = 2 2 100000\nElementType = MET_SHORT\n",
                                 "slice%05d.raw 0 99999 1")),
            volume(dir / "many.mhd"), {"100000 of its 100000 data files", "slice00000.raw"});
    refused(t,
            file("missing-list.mhd", mha("NDims = 3\nDimSize = 2 2 2\nElementType = MET_SHORT\n",
                                         "LIST\na.raw\nnone.raw")),
            volume(dir / "missing-list.mhd"), {"none.raw"});
    file("mhd.raw", body);
    accepted(t, file("detached.mhd", mha(fields, "mhd.raw")), [&] {
        const Volume v = io::readVolumeFile((dir / "detached.mhd").string());
        EXPECT_EQ(v.voxels[7], 7);
        return v.warnings;
    });
}

// ---- 3. sizes decided before allocating, against the volume budget ----

void Corpus::budget() {
    Tally t{"budget"};
    {
        Nifti n;
        n.dim = {3, 4000, 4000, 400, 1, 1, 1, 1};  // 12.8 GB of 16-bit voxels
        n.data = std::string(1 << 20, '\0');
        refused(t, file("bomb.nii.gz", gzipped(n.bytes())), volume(dir / "bomb.nii.gz"),
                {"4000x4000x400", "more than twice the volume budget"});
        refused(t, dir / "bomb.nii.gz", labels(dir / "bomb.nii.gz"),
                {"more than twice the volume budget"});
    }
    {
        // The header declares 8^3 voxels; the stream goes on for 8 MB: only 1 KB is decoded.
        Nifti n;
        n.dim = {3, 8, 8, 8, 1, 1, 1, 1};
        n.data = int16s(512) + std::string(8u << 20, '\0');
        accepted(t, file("long-stream.nii.gz", gzipped(n.bytes())), [&] {
            const Volume v = io::readVolumeFile((dir / "long-stream.nii.gz").string());
            EXPECT_EQ(v.voxels.size(), 512u);
            EXPECT_EQ(v.voxels[511], 11);
            return v.warnings;
        });
    }
    refused(t,
            file("bomb.vti",
                 vti("0 3999 0 3999 0 399", "type=\"Int16\" format=\"appended\" offset=\"0\"", "",
                     " compressor=\"vtkZLibDataCompressor\"", std::string(64, '\0'))),
            volume(dir / "bomb.vti"), {"4000x4000x400", "volume budget"});
    {
        // A zlib block header claiming a block of 2^40 bytes.
        std::string app = bytesOf(uint64_t(1)) + bytesOf(uint64_t(16)) + bytesOf(uint64_t(16)) +
                          bytesOf(uint64_t(1) << 40);
        refused(
            t,
            file("block.vti", vti("0 1 0 1 0 1", "type=\"Int16\" format=\"appended\" offset=\"0\"",
                                  "", " compressor=\"vtkZLibDataCompressor\"", app + "xxxx")),
            volume(dir / "block.vti"), {"beyond the end of the file"});
        std::string many =
            bytesOf(uint64_t(1) << 50) + bytesOf(uint64_t(16)) + bytesOf(uint64_t(16));
        refused(
            t,
            file("blocks.vti", vti("0 1 0 1 0 1", "type=\"Int16\" format=\"appended\" offset=\"0\"",
                                   "", " compressor=\"vtkZLibDataCompressor\"", many)),
            volume(dir / "blocks.vti"), {"compression header is damaged"});
        std::string big = bytesOf(uint64_t(1)) + bytesOf(uint64_t(1) << 40) + bytesOf(uint64_t(0)) +
                          bytesOf(uint64_t(10));
        refused(t,
                file("inflates.vti",
                     vti("0 1 0 1 0 1", "type=\"Int16\" format=\"appended\" offset=\"0\"", "",
                         " compressor=\"vtkZLibDataCompressor\"", big + std::string(10, 'x'))),
                volume(dir / "inflates.vti"), {"far more than its extent declares"});
    }
    refused(t, file("huge.nrrd", nrrd("short", "100000 100000 100", "", std::string(64, '\0'))),
            volume(dir / "huge.nrrd"), {"100000x100000x100", "volume budget"});
    refused(t,
            file("huge.mha",
                 mha("NDims = 3\nDimSize = 50000 50000 50000\nElementType = MET_UCHAR\n") + "x"),
            volume(dir / "huge.mha"), {"50000x50000x50000", "volume budget"});
    refused(t,
            file("layers.seg.nrrd",
                 "NRRD0004\ntype: uchar\ndimension: 4\nsizes: 200 1000 1000 100\nkinds: list "
                 "domain domain domain\n"
                 "encoding: gzip\n\n" +
                     gzipped("x")),
            labels(dir / "layers.seg.nrrd"), {"200 layers", "volume budget"});
    {
        // Extensions that niftilib would read whole: 1 GB of them in a small compressed file.
        Nifti n;
        n.voxOffset = 1e9;
        n.data = std::string(1 << 16, '\0');
        refused(t, file("extensions.nii.gz", gzipped(n.bytes())), volume(dir / "extensions.nii.gz"),
                {"header extensions"});
    }
    // The budget given is the one held to: 64^3 16-bit voxels (512 KB) need a budget of 256 KB.
    Nifti n;
    n.dim = {3, 64, 64, 64, 1, 1, 1, 1};
    n.data = int16s(std::size_t{64} * 64 * 64);
    const fs::path cube = file("cube.nii", n.bytes());
    refused(t, cube, volume(cube, 200u << 10), {"more than twice the volume budget of 200 KB"});
    accepted(t, cube, [&] { return io::readVolumeFile(cube.string(), {}, 256u << 10).warnings; });
}

// ---- 4. volume files that lie ----

void Corpus::volumeFiles() {
    Tally t{"volume files"};
    auto nii = [&](const std::string& name, const Nifti& n) { return file(name, n.bytes()); };
    Nifti good;
    good.data = int16s(64);
    {
        Nifti n = good;
        n.dim = {3, 64, 64, 64, 1, 1, 1, 1};
        refused(t, nii("dims-lie.nii", n), volume(dir / "dims-lie.nii"), {"truncated", "64x64x64"});
        refused(t, file("dims-lie.nii.gz", gzipped(n.bytes())), volume(dir / "dims-lie.nii.gz"),
                {"ends early"});
    }
    {
        Nifti n = good;
        n.voxOffset = 1e7;
        refused(t, nii("offset.nii", n), volume(dir / "offset.nii"),
                {"vox_offset", "beyond the end of the file"});
        refused(t, file("offset.nii.gz", gzipped(n.bytes())), volume(dir / "offset.nii.gz"),
                {"ends early"});
        n.voxOffset = -4;
        refused(t, nii("negative-offset.nii", n), volume(dir / "negative-offset.nii"),
                {"vox_offset"});
    }
    refused(t, file("cut.nii.gz", gzipped(good.bytes()).substr(0, 300)), volume(dir / "cut.nii.gz"),
            {"cut short"});
    {
        Nifti n = good;
        n.dim = {4, 4, 4, 4, 5, 1, 1, 1};
        n.data = int16s(std::size_t{64} * 5);
        refused(t, nii("4d.nii", n), volume(dir / "4d.nii"), {"5 volumes", "one 3-D volume"});
        n.dim = {7, 4, 4, 4, 1, 1, 1, 2};
        n.data = int16s(std::size_t{64} * 2);
        refused(t, nii("7d.nii", n), volume(dir / "7d.nii"), {"7-D", "2 volumes"});
        n.dim = {4, 4, 4, 4, 1, 1, 1, 1};
        n.data = int16s(64);
        accepted(t, nii("4d-one.nii", n),
                 [&] { return io::readVolumeFile((dir / "4d-one.nii").string()).warnings; });
    }
    {
        Nifti n = good;
        n.qformCode = 1;
        n.quatern = {0, 0, 0, 40, 0, 0};  // 40 mm beside the sform's placement
        accepted(
            t, nii("sform-qform.nii", n),
            [&] { return io::readVolumeFile((dir / "sform-qform.nii").string()).warnings; },
            "the sform was used");
        n.quatern = {0, 0, 0, 0.0001f, 0, 0};
        accepted(t, nii("sform-qform-agree.nii", n), [&] {
            auto w = io::readVolumeFile((dir / "sform-qform-agree.nii").string()).warnings;
            EXPECT_TRUE(w.empty());
            return w;
        });
    }
    for (float bad : {0.0f, std::nanf(""), -1.0f}) {
        Nifti n = good;
        n.pixdim[2] = bad;
        const std::string name =
            "pixdim-" + std::to_string(int(std::isnan(bad) ? 99 : bad)) + ".nii";
        refused(t, nii(name, n), volume(dir / name), {"pixdim[2]", "not a positive number"});
    }
    {
        Nifti n = good;
        n.datatype = 16;
        n.bitpix = 32;
        std::vector<float> v(64, 5.0f);
        v[10] = std::nanf("");
        v[20] = std::numeric_limits<float>::infinity();
        n.data = bytesOf(v);
        refused(t, nii("nan.nii", n), volume(dir / "nan.nii"),
                {"2 voxel values are not a number", "(2, 2, 0)"});
        v[10] = v[20] = 1e6f;
        n.data = bytesOf(v);
        accepted(
            t, nii("clipped.nii", n),
            [&] {
                const Volume vol = io::readVolumeFile((dir / "clipped.nii").string());
                EXPECT_EQ(vol.voxels[10], 32767);
                return vol.warnings;
            },
            "2 voxel values beyond the 16-bit range");
    }
    {
        Nifti n = good;
        n.datatype = 128;
        n.bitpix = 24;
        refused(t, nii("rgb.nii", n), volume(dir / "rgb.nii"), {"colour (RGB)"});
        n.datatype = 32;
        n.bitpix = 64;
        refused(t, nii("complex.nii", n), volume(dir / "complex.nii"), {"complex"});
        n.datatype = 4;
        n.bitpix = 8;
        refused(t, nii("bitpix.nii", n), volume(dir / "bitpix.nii"), {"contradicts itself"});
        n = good;
        n.sizeofHdr = 540;
        refused(t, nii("nifti2.nii", n), volume(dir / "nifti2.nii"), {"NIfTI-2"});
        n = good;
        n.magic = std::string("ni1\0", 4);
        refused(t, nii("pair.nii", n), volume(dir / "pair.nii"), {".hdr/.img pair"});
        n = good;
        n.magic = std::string(4, '\0');
        refused(t, nii("analyze.nii", n), volume(dir / "analyze.nii"), {"not a NIfTI-1 file"});
    }
    {
        Nifti n = good;
        n.bigEndian = true;
        std::vector<int16_t> v(64);
        for (int i = 0; i < 64; ++i)
            v[std::size_t(i)] = int16_t(i * 10);
        n.data = bytesOf(v, true);
        n.slope = 2;
        n.inter = -1000;
        accepted(t, nii("big-endian-scaled.nii", n), [&] {
            const Volume vol = io::readVolumeFile((dir / "big-endian-scaled.nii").string());
            EXPECT_EQ(vol.voxels[5], 2 * 50 - 1000)
                << "scl_slope and scl_inter applied, bytes swapped";
            return vol.warnings;
        });
    }

    const std::string fields = "NDims = 3\nDimSize = 2 2 2\nElementType = MET_SHORT\n";
    refused(t, file("negative-spacing.mha", mha(fields + "ElementSpacing = 1 -1 1\n") + int16s(8)),
            volume(dir / "negative-spacing.mha"), {"spacing along y is -1 mm", "positive"});
    refused(t, file("zero-spacing.mha", mha(fields + "ElementSpacing = 0 1 1\n") + int16s(8)),
            volume(dir / "zero-spacing.mha"), {"spacing along x is 0 mm"});
    refused(
        t,
        file("4d.mha", mha("NDims = 4\nDimSize = 2 2 2 3\nElementType = MET_SHORT\n") + int16s(24)),
        volume(dir / "4d.mha"), {"3 volumes"});
    refused(t, file("rgb.mha", mha(fields + "ElementNumberOfChannels = 3\n") + int16s(24)),
            volume(dir / "rgb.mha"), {"3 values per voxel"});
    refused(t, file("cut.mha", mha(fields) + int16s(5)), volume(dir / "cut.mha"), {"truncated"});
    refused(t,
            file("cut-z.mha",
                 mha(fields + "CompressedData = True\n") + zlibbed(int16s(8)).substr(0, 12)),
            volume(dir / "cut-z.mha"), {"ends early"});
    refused(t, file("text.mha", mha(fields + "BinaryData = False\n") + "1 2 3 4 5 6 7 8\n"),
            volume(dir / "text.mha"), {"as text"});
    accepted(t,
             file("local.mha",
                  mha(fields + "ElementSpacing = 0.5 0.5 2\nOffset = 10 20 30\n") + int16s(8, -5)),
             [&] {
                 const Volume v = io::readVolumeFile((dir / "local.mha").string());
                 EXPECT_EQ(v.voxels[7], 2);
                 EXPECT_DOUBLE_EQ(v.grid.spacing.z, 2.0);
                 EXPECT_DOUBLE_EQ(v.grid.origin.y, 20.0);
                 return v.warnings;
             });
    accepted(t, file("zlib.mha", mha(fields + "CompressedData = True\n") + zlibbed(int16s(8, 100))),
             [&] {
                 EXPECT_EQ(io::readVolumeFile((dir / "zlib.mha").string()).voxels[3], 103);
                 return std::vector<std::string>{};
             });

    const std::vector<float> floats{
        1, 2, std::nanf(""), 4, 5, 6, std::numeric_limits<float>::infinity(), 8};
    auto appendedRaw = [](const std::string& data) {
        return bytesOf(uint64_t(data.size())) + data;
    };
    refused(t,
            file("nan.vti", vti("0 1 0 1 0 1", "type=\"Float32\" format=\"appended\" offset=\"0\"",
                                "", "", appendedRaw(bytesOf(floats)))),
            volume(dir / "nan.vti"), {"2 voxel values are not a number"});
    refused(t,
            file("rgb.vti",
                 vti("0 1 0 1 0 1", "type=\"UInt8\" NumberOfComponents=\"3\" format=\"ascii\"",
                     "1 2 3 4 5 6")),
            volume(dir / "rgb.vti"), {"3 values per voxel"});
    refused(t,
            file("short.vti", vti("0 1 0 1 0 1", "type=\"Int16\" format=\"appended\" offset=\"0\"",
                                  "", "", appendedRaw(int16s(3)))),
            volume(dir / "short.vti"), {"hold 6 bytes"});
    refused(t,
            file("few-values.vti",
                 vti("0 1 0 1 0 3", "type=\"Int16\" format=\"ascii\"", "1 2 3 4 5 6 7 8")),
            volume(dir / "few-values.vti"), {"ends early"});
    refused(t, file("polydata.vti", "<VTKFile type=\"PolyData\"><PolyData></PolyData></VTKFile>"),
            volume(dir / "polydata.vti"), {"not an image"});
    accepted(t,
             file("ascii.vti",
                  vti("0 1 0 1 0 1", "type=\"Int16\" format=\"ascii\"", " 1 2 3 4\n 5 6 7 -8 ")),
             [&] {
                 EXPECT_EQ(io::readVolumeFile((dir / "ascii.vti").string()).voxels[7], -8);
                 return std::vector<std::string>{};
             });
    {
        // Inline base64, header and data encoded together; the extent starting at 10 moves the
        // origin.
        const std::string raw = bytesOf(uint64_t(16)) + int16s(8, 40);
        static const char* k64 = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
        std::string b64;
        for (std::size_t i = 0; i < raw.size(); i += 3) {
            const unsigned v = unsigned((unsigned char)raw[i]) << 16 |
                               (i + 1 < raw.size() ? unsigned((unsigned char)raw[i + 1]) << 8 : 0) |
                               (i + 2 < raw.size() ? unsigned((unsigned char)raw[i + 2]) : 0);
            b64 += k64[(v >> 18) & 63];
            b64 += k64[(v >> 12) & 63];
            b64 += i + 1 < raw.size() ? k64[(v >> 6) & 63] : '=';
            b64 += i + 2 < raw.size() ? k64[v & 63] : '=';
        }
        accepted(t,
                 file("binary.vti", vti("10 11 0 1 0 1", "type=\"Int16\" format=\"binary\"", b64)),
                 [&] {
                     const Volume v = io::readVolumeFile((dir / "binary.vti").string());
                     EXPECT_EQ(v.voxels[2], 42);
                     EXPECT_DOUBLE_EQ(v.grid.origin.x, 10.0) << "VTK's origin is that of index 0";
                     return v.warnings;
                 });
        // Compressed in two zlib blocks.
        const std::string data = int16s(8, 7);
        const std::string b1 = zlibbed(data.substr(0, 8)), b2 = zlibbed(data.substr(8));
        const std::string app = bytesOf(uint64_t(2)) + bytesOf(uint64_t(8)) + bytesOf(uint64_t(8)) +
                                bytesOf(uint64_t(b1.size())) + bytesOf(uint64_t(b2.size())) + b1 +
                                b2;
        accepted(
            t,
            file("zlib.vti", vti("0 1 0 1 0 1", "type=\"Int16\" format=\"appended\" offset=\"0\"",
                                 "", " compressor=\"vtkZLibDataCompressor\"", app)),
            [&] {
                EXPECT_EQ(io::readVolumeFile((dir / "zlib.vti").string()).voxels[6], 13);
                return std::vector<std::string>{};
            });
    }

    std::vector<float> nanFloats(8, 1.0f);
    nanFloats[3] = std::nanf("");
    refused(t, file("nan.nrrd", nrrd("float", "2 2 2", "", bytesOf(nanFloats))),
            volume(dir / "nan.nrrd"), {"not a number"});
    refused(t,
            file("long-line.nrrd",
                 nrrd("short", "2 2 2", "# " + std::string(70000, 'x') + "\n", int16s(8))),
            volume(dir / "long-line.nrrd"), {"line 7", "characters long"});
    refused(
        t,
        file("cut.nrrd", nrrd("short", "8 8 8", "", gzipped(int16s(512)).substr(0, 200), "gzip")),
        volume(dir / "cut.nrrd"), {"ends early"});
    refused(t, file("cut-header.nrrd", nrrd("short", "2 2 2", "", "").substr(0, 40)),
            volume(dir / "cut-header.nrrd"), {"malformed NRRD header line 4"});
    accepted(t, file("gzip.nrrd", nrrd("short", "2 2 2", "", gzipped(int16s(8, 3)), "gzip")), [&] {
        EXPECT_EQ(io::readVolumeFile((dir / "gzip.nrrd").string()).voxels[7], 10);
        return std::vector<std::string>{};
    });
    accepted(
        t, file("byte-skip.nrrd", nrrd("short", "2 2 2", "byte skip: -1\n", "junk" + int16s(8, 1))),
        [&] {
            EXPECT_EQ(io::readVolumeFile((dir / "byte-skip.nrrd").string()).voxels[0], 1)
                << "the data end the file";
            return std::vector<std::string>{};
        });
    accepted(
        t,
        file("big-values.nrrd",
             nrrd("int", "2 2 2", "", bytesOf(std::vector<int32_t>{1, 2, 3, 4, 5, 6, 7, 100000}))),
        [&] { return io::readVolumeFile((dir / "big-values.nrrd").string()).warnings; },
        "1 voxel value beyond the 16-bit range");
}

// ---- 5. label maps that are not label maps, and their names ----

void Corpus::labelMaps() {
    Tally t{"label maps"};
    auto floats = [](const std::vector<float>& v) { return bytesOf(v); };
    refused(
        t,
        file("nan.nrrd", nrrd("float", "2 2 2", "", floats({0, 1, 1, 0, 0, std::nanf(""), 0, 0}))),
        labels(dir / "nan.nrrd"), {"voxel (1, 0, 1)", "NaN"});
    refused(t,
            file("minus-one.nrrd", nrrd("short", "2 2 2", "",
                                        bytesOf(std::vector<int16_t>{0, 1, -1, 0, 0, 0, 0, 0}))),
            labels(dir / "minus-one.nrrd"), {"holds -1", "negative"});
    refused(t,
            file("fraction.nrrd", nrrd("float", "2 2 2", "", floats({0, 1, 1.5f, 0, 0, 0, 0, 0}))),
            labels(dir / "fraction.nrrd"), {"holds 1.5", "not a whole number"});
    refused(t,
            file("70000.nrrd", nrrd("int", "2 2 2", "",
                                    bytesOf(std::vector<int32_t>{0, 1, 70000, 0, 0, 0, 0, 0}))),
            labels(dir / "70000.nrrd"), {"holds 70000", "beyond the largest label value 65535"});
    {
        // A CT: 40^3 voxels of HU from -1024 up.
        std::vector<int16_t> ct(std::size_t{40} * 40 * 40);
        for (std::size_t i = 0; i < ct.size(); ++i)
            ct[i] = int16_t(-1024 + int(i % 3000));
        refused(t, file("ct.nrrd", nrrd("short", "40 40 40", "", bytesOf(ct))),
                labels(dir / "ct.nrrd"), {"looks like a CT", "-1024"});
        std::vector<uint16_t> ct16(ct.size());
        for (std::size_t i = 0; i < ct.size(); ++i)
            ct16[i] = uint16_t(i % 3000);
        refused(t, file("ct-unsigned.nrrd", nrrd("ushort", "40 40 40", "", bytesOf(ct16))),
                labels(dir / "ct-unsigned.nrrd"),
                {"looks like a CT", "more than 1000 different values"});
        Nifti n;
        n.dim = {3, 40, 40, 40, 1, 1, 1, 1};
        n.data = bytesOf(ct);
        refused(t, file("ct.nii.gz", gzipped(n.bytes())), labels(dir / "ct.nii.gz"),
                {"looks like a CT"});
    }
    {
        Nifti n;
        n.datatype = 16;
        n.bitpix = 32;
        std::vector<float> v(64, 0.0f);
        v[9] = 2.25f;
        n.data = bytesOf(v);
        refused(t, file("fraction.nii", n.bytes()), labels(dir / "fraction.nii"),
                {"2.25", "voxel (1, 2, 0)"});
        v[9] = 3.0f;
        n.data = bytesOf(v);
        accepted(t, file("float-labels.nii", n.bytes()), [&] {
            const LabelMap m = io::readLabelMap((dir / "float-labels.nii").string());
            EXPECT_EQ(m.segments.size(), 1u);
            EXPECT_EQ(m.labels[9], 3);
            return m.warnings;
        });
    }
    refused(t,
            file("70000.mha", mha("NDims = 3\nDimSize = 2 2 2\nElementType = MET_INT\n") +
                                  bytesOf(std::vector<int32_t>{0, 0, 0, 0, 0, 0, 0, 70000})),
            labels(dir / "70000.mha"), {"70000", "voxel (1, 1, 1)"});
    accepted(t,
             file("40000.mha", mha("NDims = 3\nDimSize = 2 2 2\nElementType = MET_INT\n") +
                                   bytesOf(std::vector<int32_t>{0, 0, 0, 0, 0, 0, 7, 40000})),
             [&] {
                 const LabelMap m = io::readLabelMap((dir / "40000.mha").string());
                 EXPECT_EQ(m.labels[7], 40000) << "int32 labels are not truncated";
                 return m.warnings;
             });
    refused(t,
            file("layers-as-volume.seg.nrrd",
                 "NRRD0004\ntype: uchar\ndimension: 4\nsizes: 3 2 2 2\n"
                 "kinds: list domain domain domain\nencoding: raw\n\n" +
                     std::string(24, '\1')),
            volume(dir / "layers-as-volume.seg.nrrd"), {"holds 3 volumes"});
    refused(t,
            file("layer.seg.nrrd",
                 "NRRD0004\ntype: short\ndimension: 4\nsizes: 2 2 2 1\nkinds: list domain domain "
                 "domain\n"
                 "encoding: raw\nendian: little\n\n" +
                     bytesOf(std::vector<int16_t>{0, 1, 0, 0, 0, 0, -3, 0})),
            labels(dir / "layer.seg.nrrd"), {"holds -3", "layer 0"});

    accepted(t,
             file("names.seg.nrrd",
                  "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: raw\n"
                  "Segment0_Name:=Leber\xff\x01\nSegment0_LabelValue:=1\n\n" +
                      std::string("\0\1\0\0\0\0\0\0", 8)),
             [&] {
                 const LabelMap m = io::readLabelMap((dir / "names.seg.nrrd").string());
                 EXPECT_EQ(m.segments.at(0).name, "Leber??")
                     << "a name that is not UTF-8 is made readable, not dropped";
                 return m.warnings;
             });
    const fs::path map =
        file("map.nrrd", nrrd("uchar", "2 2 2", "", std::string("\0\1\2\0\0\0\0\3", 8)));
    auto names = [&](const std::string& name, const std::string& text) {
        const fs::path p = file(name, text);
        return std::pair{p, std::function<void()>([=] {
                             LabelMap m = io::readLabelMap(map.string());
                             io::applyLabelNames(m, p.string());
                         })};
    };
    for (const auto& [name, text, words] :
         std::vector<std::tuple<std::string, std::string, std::vector<std::string>>>{
             {"beyond.tsv", "label\tname\n70000\tliver\n", {"line 2", "70000"}},
             {"negative.tsv", "1\tliver\n-2\tspleen\n", {"line 2", "-2"}},
             {"word.tsv", "1\tliver\nfour\tspleen\n", {"line 2", "not a whole number"}},
             {"fraction.tsv", "1.5\tliver\n", {"line 1", "not a whole number"}},
             {"empty-name.tsv", "1\t \n", {"line 1", "empty name"}},
             {"latin1.tsv",
              "1\tR\xfc"
              "cken\n",
              {"line 1", "not UTF-8"}},
             {"control.tsv", "1\tli\x01ver\n", {"line 1", "control character"}},
             {"long.tsv", "1\t" + std::string(300, 'a') + "\n", {"line 1", "longer than 256"}},
             {"no-tab.tsv", "1\tliver\n2 spleen\n", {"line 2", "no tab"}},
             {"twice.tsv",
              "1\tliver\n2\tspleen\n1\tkidney\n",
              {"line 3", "\"kidney\"", "\"liver\""}}}) {
        const auto [p, call] = names(name, text);
        refused(t, p, call, words);
    }
    {
        const auto [p, call] =
            names("good.tsv",
                  "\xEF\xBB\xBFlabel\tname\r\n# a comment\r\n0\tbackground\r\n1\tliver\tred\r\n"
                  "2\tspleen\r\n3\tkidney\r\n3\tkidney\r\n\r\n");
        accepted(t, p, [&, p = p] {
            LabelMap m = io::readLabelMap(map.string());
            io::applyLabelNames(m, p.string());
            EXPECT_EQ(m.segments.at(0).name, "liver") << "further columns are not part of the name";
            EXPECT_EQ(m.segments.at(2).name, "kidney");
            return m.warnings;
        });
    }
}

// ---- 6. bombs: headers that claim far more than their data hold, refused before allocating ----

void Corpus::bombs() {
    Tally t{"bombs"};
    // The small abdomen's label map (TotalSegmentator) claiming 800 times its 30 slices: 296 MB
    // (591 MB as labels) from 35 KB of compressed data, which cannot hold more than 36 MB.
    const std::string seg = sharedNifti("labels/totalseg-small-seg.nii.gz");
    {
        std::string b = seg;
        put<int16_t>(b, 46, 24000);  // dim[3]
        const fs::path p = file("labels-800x.nii.gz", compressed(b, true));
        refused(t, p, labels(p), {"122x101x24000", "ends early", "can inflate to at most"});
        refused(t, p, volume(p), {"ends early", "can inflate to at most"});
    }
    // Its CT claiming 400 times its slices (296 MB of 16-bit voxels), over its own voxels and 64 MB
    // of zeros: 550 KB of compressed data that could hold as much, but end at 65 MB.
    {
        std::string b = sharedNifti("labels/totalseg-small-ct.nii.gz");
        put<int16_t>(b, 46, 12000);
        const fs::path p = file("ct-400x.nii.gz", compressed(b, true, std::size_t(64) << 20));
        refused(t, p, volume(p), {"122x101x12000", "ends early", "the compressed data holds"});
    }
    // A whole stream of zeros, 1024x1024x64 bytes in the label map's header: 65 KB for 67 MB, an
    // image of one value with nothing to show.
    {
        std::string b = seg.substr(0, 352);
        put<float>(b, 108, 352.0f);  // vox_offset: no extensions
        put<int16_t>(b, 42, 1024);
        put<int16_t>(b, 44, 1024);
        put<int16_t>(b, 46, 64);
        const fs::path p = file("zeros.nii.gz", compressed(b, true, std::size_t(64) << 20));
        refused(t, p, volume(p), {"are one and the same", "nothing to show"});
        refused(t, p, labels(p), {"are one and the same"});
    }
    // The 8-bit chest (MetaImage, zlib) claiming 100 times its slices: 871 MB from 1.5 MB.
    {
        const fs::path p =
            file("chest-100x.mha", replaced(sharedBytes("volumes/lidc-chest-8bit.mha"),
                                            "DimSize = 256 256 133", "DimSize = 256 256 13300"));
        refused(t, p, volume(p), {"256x256x13300", "ends early", "the compressed data holds"});
    }
    // The engine (VTK, zlib blocks) claiming 16 times its slices: its block header says 8 MB.
    {
        const std::string engine = sharedBytes("volumes/engine.vti");
        const std::string extent = "0 255 0 255 0 127";
        const fs::path p = file(
            "engine-16x.vti",
            replaced(replaced(engine, extent, "0 255 0 255 0 2047"), extent, "0 255 0 255 0 2047"));
        refused(t, p, volume(p), {"256x256x2048", "inflate to 8388608 bytes"});
    }
    // 64 zlib blocks of 1 MB of zeros each (1 KB compressed) for 1024x1024x64 bytes; then one
    // block that inflates to half its size.
    {
        const std::size_t mb = std::size_t(1) << 20;
        const std::string block = compressed("", false, mb), half = compressed("", false, mb / 2);
        auto blocks = [&](std::size_t shortOne) {
            std::string head =
                bytesOf(uint64_t(64)) + bytesOf(uint64_t(mb)) + bytesOf(uint64_t(mb));
            std::string data;
            for (std::size_t b = 0; b < 64; ++b) {
                const std::string& z = b == shortOne ? half : block;
                head += bytesOf(uint64_t(z.size()));
                data += z;
            }
            return vti("0 1023 0 1023 0 63", "type=\"UInt8\" format=\"appended\" offset=\"0\"", "",
                       " compressor=\"vtkZLibDataCompressor\"", head + data);
        };
        const fs::path zeros = file("zero-blocks.vti", blocks(64));
        refused(t, zeros, volume(zeros), {"are one and the same", "nothing to show"});
        const fs::path cut = file("short-block.vti", blocks(9));
        refused(t, cut, volume(cut),
                {"compressed block 10 of 64 inflates to 524288 bytes, its header says 1048576"});
    }
    // The tooth (NRRD) gzip-compressed, claiming 50 times its slices: 78 MB from 1 MB.
    {
        const std::string tooth = sharedBytes("volumes/tooth.nrrd");
        const std::size_t voxels = std::size_t(103) * 94 * 161;
        const std::string header = replaced(replaced(tooth.substr(0, tooth.size() - voxels),
                                                     "sizes: 103 94 161", "sizes: 103 94 8050"),
                                            "encoding: raw", "encoding: gzip");
        const fs::path p =
            file("tooth-50x.nrrd", header + compressed(tooth.substr(tooth.size() - voxels), true));
        refused(t, p, volume(p), {"103x94x8050", "ends early", "the compressed data holds"});
    }
    // A Slicer segmentation of two layers over the dcmqi liver's grid, claiming 1000 times its 3
    // slices: 3.1 GB of labels from a few KB.
    {
        const LabelMap liver = io::readLabelMap(test::sharedData("seg/dcmqi/liver_seg.nrrd"));
        std::vector<uint16_t> two;
        for (uint16_t v : liver.labels) {
            two.push_back(v);
            two.push_back(uint16_t(v ? 2 : 0));
        }
        const fs::path p =
            file("layers-1000x.seg.nrrd",
                 "NRRD0004\ntype: ushort\ndimension: 4\nsizes: 2 512 512 3000\n"
                 "kinds: list domain domain domain\nspace: left-posterior-superior\n"
                 "space directions: none (0.81,0,0) (0,0.81,0) (0,0,1)\nencoding: gzip\n"
                 "endian: little\n\n" +
                     compressed(bytesOf(two), true));
        refused(t, p, labels(p), {"512x512x3000", "ends early", "can inflate to at most"});
    }
    // The control: the chest as shared.
    accepted(t, test::sharedData("volumes/lidc-chest-8bit.mha"), [&] {
        const Volume v = io::readVolumeFile(test::sharedData("volumes/lidc-chest-8bit.mha"));
        EXPECT_EQ(v.grid.dims, (std::array<int, 3>{256, 256, 133}));
        return v.warnings;
    });
}

// ---- 7. Slicer segment fields that disagree with the voxels ----

void Corpus::segmentFields() {
    Tally t{"segment fields"};
    // The small abdomen's label map as a .seg.nrrd, with the segment fields given.
    const LabelMap small = io::readLabelMap(test::sharedData("labels/totalseg-small-seg.nii.gz"));
    ASSERT_GE(small.segments.size(), 5u);
    const std::string voxels = bytesOf(small.labels);
    auto seg = [&](const std::string& name, const std::string& fields) {
        return file(name,
                    "NRRD0004\ntype: ushort\ndimension: 3\nsizes: 122 101 30\n"
                    "space: left-posterior-superior\n"
                    "space directions: (3,0,0) (0,3,0) (0,0,3)\nencoding: raw\nendian: little\n" +
                        fields + "\n" + voxels);
    };
    auto field = [](int n, const std::string& name, int value) {
        const std::string k = "Segment" + std::to_string(n) + "_";
        return k + "Name:=" + name + "\n" + k + "LabelValue:=" + std::to_string(value) + "\n";
    };
    std::string every;  // each value present, named "structure V", Segment0 onwards
    for (std::size_t k = 0; k < small.segments.size(); ++k)
        every += field(int(k), "structure " + std::to_string(small.segments[k].value),
                       small.segments[k].value);
    const int v0 = small.segments[0].value, v1 = small.segments[1].value;
    bool gaps = false;
    for (std::size_t k = 1; k < small.segments.size(); ++k)
        gaps = gaps || small.segments[k].value != small.segments[k - 1].value + 1;

    // Every value named, its numbering with gaps (TotalSegmentator's classes): nothing to say.
    {
        const fs::path p = seg("consistent.seg.nrrd", every);
        accepted(t, p, [&] {
            EXPECT_TRUE(gaps) << "the shared map's values have gaps";
            const LabelMap m = io::readLabelMap(p.string());
            EXPECT_EQ(m.segments.size(), small.segments.size());
            for (const Segment& s : m.segments)
                EXPECT_EQ(s.name, "structure " + std::to_string(s.value));
            EXPECT_TRUE(m.warnings.empty()) << m.warnings.front();
            return m.warnings;
        });
    }
    refused(t, seg("same-name.seg.nrrd", field(0, "liver", v0) + field(1, "Liver", v1)),
            labels(dir / "same-name.seg.nrrd"),
            {"two segments have the same name",
             "\"liver\" (Segment0, label value " + std::to_string(v0) + ")",
             "\"Liver\" (Segment1, label value " + std::to_string(v1) + ")"});
    refused(
        t,
        seg("same-name-spaces.seg.nrrd", field(0, "kidney left", v0) + field(1, "Kidney_Left", v1)),
        labels(dir / "same-name-spaces.seg.nrrd"), {"two segments have the same name"});
    refused(t, seg("same-value.seg.nrrd", field(0, "liver", v0) + field(1, "spleen", v0)),
            labels(dir / "same-value.seg.nrrd"),
            {"two segments share label value " + std::to_string(v0), "\"liver\"", "\"spleen\""});
    {
        std::string some;
        for (std::size_t k = 0; k + 2 < small.segments.size(); ++k)
            some += field(int(k), "structure " + std::to_string(small.segments[k].value),
                          small.segments[k].value);
        const std::string last = std::to_string(small.segments.back().value);
        const fs::path p = seg("undeclared.seg.nrrd", some);
        accepted(
            t, p,
            [&] {
                const LabelMap m = io::readLabelMap(p.string());
                EXPECT_EQ(m.segments.back().name, "label " + last);
                return m.warnings;
            },
            "and " + last + " are carried by voxels but named by no segment of the file");
    }
    {
        const fs::path p =
            seg("empty-segment.seg.nrrd", every + field(int(small.segments.size()), "tumour", 999));
        accepted(
            t, p, [&] { return io::readLabelMap(p.string()).warnings; },
            "segment \"tumour\" (Segment" + std::to_string(small.segments.size()) +
                ", label value 999) has no voxels; it is left out of the segment list");
    }
    {
        // Segment2's fields gone: those after it were dropped without a word before.
        std::string gapped;
        for (std::size_t k = 0; k < small.segments.size(); ++k)
            if (k != 2)
                gapped += field(int(k), "structure " + std::to_string(small.segments[k].value),
                                small.segments[k].value);
        const fs::path p = seg("index-gap.seg.nrrd", gapped);
        accepted(
            t, p,
            [&] {
                const LabelMap m = io::readLabelMap(p.string());
                EXPECT_EQ(m.segments.back().name,
                          "structure " + std::to_string(small.segments.back().value))
                    << "the segments after the gap are read";
                return m.warnings;
            },
            "its segment fields skip Segment2");
    }
    // Two layers (the map twice, so every segment overlaps its copy).
    {
        std::vector<uint16_t> two;
        for (uint16_t v : small.labels) {
            two.push_back(v);
            two.push_back(v);
        }
        auto layered = [&](const std::string& name, const std::string& fields) {
            return file(name,
                        "NRRD0004\ntype: ushort\ndimension: 4\nsizes: 2 122 101 30\n"
                        "kinds: list domain domain domain\nspace: left-posterior-superior\n"
                        "space directions: none (3,0,0) (0,3,0) (0,0,3)\nencoding: raw\n"
                        "endian: little\n" +
                            fields + "\n" + bytesOf(two));
        };
        auto inLayer = [](int n, int layer) {
            return "Segment" + std::to_string(n) + "_Layer:=" + std::to_string(layer) + "\n";
        };
        const fs::path twice =
            layered("layers-same-name.seg.nrrd",
                    field(0, "liver", v0) + inLayer(0, 0) + field(1, "liver", v0) + inLayer(1, 1));
        refused(t, twice, labels(twice),
                {"two segments have the same name", "\"liver\" (Segment0, label value ",
                 "\"liver\" (Segment1, label value " + std::to_string(v0) + ", layer 1)"});
        const fs::path half =
            layered("layers-undeclared.seg.nrrd", field(0, "liver", v0) + inLayer(0, 0));
        accepted(
            t, half, [&] { return io::readLabelMap(half.string()).warnings; },
            "carried by voxels but named by no segment of the file");
    }
}

// ---- 8. files that give no orientation ----

void Corpus::orientation() {
    Tally t{"orientation"};
    const std::string unknown =
        "orientation unknown: assumed the file's axes run to the patient's "
        "left, posterior and superior (LPS); orientation letters are not drawn";
    // Read `p` as a volume, or a label map, that must (or must not) say its orientation is unknown.
    auto volumeSays = [&](const fs::path& p, bool says) {
        return [=] {
            const Volume v = io::readVolumeFile(p.string());
            EXPECT_EQ(v.orientationKnown, !says) << p.filename();
            EXPECT_EQ(saysOrientationUnknown(v.warnings), says) << p.filename();
            if (says) {
                EXPECT_TRUE(v.grid.direction.m == Mat3::identity().m) << "taken as L, P, S";
            }
            return v.warnings;
        };
    };
    auto labelsSay = [&](const fs::path& p, bool says) {
        return [=] {
            const LabelMap m = io::readLabelMap(p.string());
            EXPECT_EQ(m.orientationKnown, !says) << p.filename();
            EXPECT_EQ(saysOrientationUnknown(m.warnings), says) << p.filename();
            return m.warnings;
        };
    };

    // The 8-bit chest: its TransformMatrix, none, and the identity written out.
    const std::string chest = sharedBytes("volumes/lidc-chest-8bit.mha");
    accepted(t, test::sharedData("volumes/lidc-chest-8bit.mha"),
             volumeSays(test::sharedData("volumes/lidc-chest-8bit.mha"), false));
    const fs::path bare = file("chest-no-matrix.mha", withoutLine(chest, "TransformMatrix ="));
    accepted(t, bare, volumeSays(bare, true),
             unknown + " (" + bare.string() + ": the MetaImage header gives no TransformMatrix)");
    {
        const std::size_t at = chest.find("TransformMatrix =");
        const std::string identity = chest.substr(0, at) + "TransformMatrix = 1 0 0 0 1 0 0 0 1\n" +
                                     chest.substr(chest.find('\n', at) + 1);
        const fs::path p = file("chest-identity.mha", identity);
        accepted(t, p, volumeSays(p, false));
    }
    // The chest as NIfTI: qform and sform codes 0; sform code 1; qform code 1 alone.
    {
        const Volume v = io::readVolumeFile(test::sharedData("volumes/lidc-chest-8bit.mha"));
        Nifti n;
        n.dim = {
            3, int16_t(v.grid.dims[0]), int16_t(v.grid.dims[1]), int16_t(v.grid.dims[2]), 1, 1, 1,
            1};
        n.pixdim = {
            1, float(v.grid.spacing.x), float(v.grid.spacing.y), float(v.grid.spacing.z), 1, 1, 1,
            1};
        n.data = bytesOf(v.voxels);
        const Mat3 m = v.grid.indexToLpsMatrix();
        for (int r = 0; r < 3; ++r) {
            const double ras = r < 2 ? -1 : 1;  // NIfTI's world is RAS
            for (int c = 0; c < 3; ++c)
                n.srow[std::size_t(4 * r + c)] = float(ras * m.m[std::size_t(r)][std::size_t(c)]);
            n.srow[std::size_t(4 * r + 3)] = float(ras * v.grid.origin[r]);
        }
        n.qformCode = 0;
        n.sformCode = 0;
        const fs::path codes0 = file("chest-codes-0.nii", n.bytes());
        accepted(
            t, codes0, volumeSays(codes0, true),
            unknown + " (" + codes0.string() + ": its NIfTI qform_code and sform_code are both 0)");
        n.sformCode = 1;
        const fs::path sform = file("chest-sform-1.nii", n.bytes());
        accepted(t, sform, [&] {
            std::vector<std::string> w = volumeSays(sform, false)();
            const Volume placed = io::readVolumeFile(sform.string());
            EXPECT_TRUE(placed.grid.sameAs(v.grid, 1e-3)) << "the sform places it as the MetaImage";
            return w;
        });
        n.sformCode = 0;
        n.qformCode = 1;
        const fs::path qform = file("chest-qform-1.nii.gz", gzipped(n.bytes()));
        accepted(t, qform, volumeSays(qform, false));
    }
    // The small abdomen's label map: as shared (sform code 2), codes 0, sform code 1.
    {
        std::string seg = sharedNifti("labels/totalseg-small-seg.nii.gz");
        accepted(t, test::sharedData("labels/totalseg-small-seg.nii.gz"),
                 labelsSay(test::sharedData("labels/totalseg-small-seg.nii.gz"), false));
        put<int16_t>(seg, 252, 0);
        put<int16_t>(seg, 254, 0);
        const fs::path codes0 = file("labels-codes-0.nii.gz", compressed(seg, true));
        accepted(t, codes0, labelsSay(codes0, true), "orientation unknown: assumed");
        put<int16_t>(seg, 254, 1);
        const fs::path sform = file("labels-sform-1.nii.gz", compressed(seg, true));
        accepted(t, sform, labelsSay(sform, false));
    }
    // The tooth (NRRD, LPS with space directions): as shared, without its space, without its
    // directions.
    {
        const std::string tooth = sharedBytes("volumes/tooth.nrrd");
        accepted(t, test::sharedData("volumes/tooth.nrrd"),
                 volumeSays(test::sharedData("volumes/tooth.nrrd"), false));
        const fs::path noSpace = file("tooth-no-space.nrrd", withoutLine(tooth, "space: "));
        accepted(t, noSpace, volumeSays(noSpace, true),
                 "(" + noSpace.string() + ": the NRRD header names no patient space");
        const fs::path noDirections = file(
            "tooth-no-directions.nrrd",
            replaced(
                replaced(tooth, "space directions: (1,0,0) (0,1,0) (0,0,1)\n", "spacings: 1 1 1\n"),
                "space origin: (0,0,0)\n", ""));
        accepted(t, noDirections, volumeSays(noDirections, true),
                 "(" + noDirections.string() + ": the NRRD header gives no \"space directions\")");
        // headsq's quarter.nhdr names a space that is not the patient's ("3D-left-handed").
        const fs::path headsq = test::sharedData("volumes/headsq/quarter.nhdr");
        accepted(t, headsq, volumeSays(headsq, true), "orientation unknown: assumed");
    }
    // The dcmqi liver label map (NRRD, gzip) without its space.
    {
        const fs::path p = file("liver-no-space.nrrd",
                                withoutLine(sharedBytes("seg/dcmqi/liver_seg.nrrd"), "space: "));
        accepted(t, p, labelsSay(p, true), "orientation unknown: assumed");
        accepted(t, test::sharedData("seg/dcmqi/liver_seg.nrrd"),
                 labelsSay(test::sharedData("seg/dcmqi/liver_seg.nrrd"), false));
    }
    // The engine (.vti) has no Direction; with one written out it is placed.
    {
        const fs::path engine = test::sharedData("volumes/engine.vti");
        accepted(t, engine, volumeSays(engine, true),
                 "(" + engine.string() + ": the VTK image gives no Direction)");
        const fs::path p = file("engine-direction.vti",
                                replaced(sharedBytes("volumes/engine.vti"), "Spacing=\"1 1 1\"",
                                         "Spacing=\"1 1 1\" Direction=\"1 0 0 0 1 0 0 0 1\""));
        accepted(t, p, volumeSays(p, false));
    }
}

// ---- 9. binary STL files whose 80-byte header starts with "solid" ----

void Corpus::solidBinaryStl() {
    Tally t{"solid binary STL"};
    // The foot bones (PLY) as a binary STL whose header starts with "solid", as CAD exporters
    // write them.
    const Mesh foot = io::readMesh(test::sharedData("meshes/footbones.ply"));
    std::string stl = std::string("solid footbones, exported as binary").append(44, ' ') + ' ';
    stl.resize(80, ' ');
    stl += bytesOf(uint32_t(foot.triangles.size()));
    for (const auto& tri : foot.triangles) {
        stl += std::string(12, '\0');
        for (uint32_t i : tri) {
            const Vec3 v = foot.vertices[i];
            stl += bytesOf(std::vector<float>{float(v.x), float(v.y), float(v.z)});
        }
        stl += std::string(2, '\0');
    }
    ASSERT_EQ(stl.size(), 84 + 50 * foot.triangles.size());
    // STL has no shared vertices: corners at one position are merged again on reading.
    std::set<std::array<float, 3>> corners;
    for (const auto& tri : foot.triangles)
        for (uint32_t i : tri)
            corners.insert(
                {float(foot.vertices[i].x), float(foot.vertices[i].y), float(foot.vertices[i].z)});
    auto sameAsFoot = [&](const fs::path& p) {
        return [=, &foot, &corners] {
            const Mesh m = io::readMesh(p.string());
            EXPECT_EQ(m.triangles.size(), foot.triangles.size()) << p.filename();
            EXPECT_EQ(m.vertices.size(), corners.size()) << p.filename();
            return std::vector<std::string>{};
        };
    };
    const fs::path binary = file("foot-solid-header.stl", stl);
    accepted(t, binary, sameAsFoot(binary));
    const fs::path padded = file("foot-solid-header-padded.stl", stl + std::string(2, '\0'));
    accepted(t, padded, sameAsFoot(padded));
    const fs::path cut = file("foot-solid-header-cut.stl", stl.substr(0, stl.size() - 30));
    refused(t, cut, mesh(cut),
            {"the binary STL file declares " + std::to_string(foot.triangles.size()) + " triangles",
             "cut short"});
    // The same mesh as a text STL.
    std::string text = "solid footbones\n";
    for (const auto& tri : foot.triangles) {
        text += "facet normal 0 0 0\n outer loop\n";
        for (uint32_t i : tri) {
            char line[128];
            std::snprintf(line, sizeof line, "  vertex %.9g %.9g %.9g\n", foot.vertices[i].x,
                          foot.vertices[i].y, foot.vertices[i].z);
            text += line;
        }
        text += " endloop\nendfacet\n";
    }
    text += "endsolid footbones\n";
    const fs::path ascii = file("foot-text.stl", text);
    accepted(t, ascii, sameAsFoot(ascii));
}

}  // namespace clearview::test::hostile
