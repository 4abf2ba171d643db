#include "io/NiftiHeader.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <sstream>

#include "core/BoundedFile.h"
#include "core/Error.h"
#include "core/Text.h"
#include "io/ImageHeaders.h"

namespace clearview::io {

namespace {

struct Bytes {
    const std::string& b;
    bool swap;
    template <typename T>
    T at(std::size_t offset) const {
        unsigned char raw[sizeof(T)];
        std::memcpy(raw, b.data() + offset, sizeof(T));
        if (swap)
            std::reverse(raw, raw + sizeof(T));
        T v;
        std::memcpy(&v, raw, sizeof(T));
        return v;
    }
};

// NIfTI world (RAS) -> LPS: x and y negated.
NiftiPlacement toLps(int code, const Mat3& ras, Vec3 rasOffset) {
    NiftiPlacement p;
    p.code = code;
    p.matrix = ras;
    for (int c = 0; c < 3; ++c) {
        p.matrix.m[0][c] = -p.matrix.m[0][c];
        p.matrix.m[1][c] = -p.matrix.m[1][c];
    }
    p.offset = {-rasOffset.x, -rasOffset.y, rasOffset.z};
    return p;
}

}  // namespace

NiftiHeader parseNiftiHeader(const std::string& bytes, const std::string& path, bool compressed) {
    if (bytes.size() < 4)
        throw InputError(path + ": not a NIfTI file (it is shorter than a NIfTI header)");
    int32_t sizeofHdr;
    std::memcpy(&sizeofHdr, bytes.data(), 4);
    bool swap = false;
    if (sizeofHdr != 348) {
        const uint32_t u = uint32_t(sizeofHdr);
        const int32_t swapped =
            int32_t((u >> 24) | ((u >> 8) & 0xff00) | ((u << 8) & 0xff0000) | (u << 24));
        if (swapped == 540 || sizeofHdr == 540)
            throw InputError(
                path + ": a NIfTI-2 file, which this program does not read (save it as NIfTI-1)");
        if (swapped != 348)
            throw InputError(
                path + ": not a NIfTI file (its header does not start with the NIfTI size 348)");
        swap = true;
    }
    if (bytes.size() < kNiftiHeaderBytes)
        throw InputError(path + ": the NIfTI header is cut short (" + std::to_string(bytes.size()) +
                         " of 348 bytes)");
    const Bytes b{bytes, swap};
    const std::string magic = bytes.substr(344, 4);
    if (magic == std::string("ni1\0", 4))
        throw InputError(
            path +
            ": the header of a NIfTI .hdr/.img pair; open a single-file NIfTI (.nii or .nii.gz)");
    if (magic != std::string("n+1\0", 4))
        throw InputError(path + ": not a NIfTI-1 file (no \"n+1\" mark; an old Analyze 7.5 file?)");

    NiftiHeader h;
    const int ndim = b.at<int16_t>(40);
    if (ndim < 1 || ndim > 7)
        throw InputError(path + ": NIfTI dimension count " + std::to_string(ndim) +
                         " is not 1 to 7");
    std::array<long, 8> dim{};
    for (int a = 1; a <= 7; ++a)
        dim[std::size_t(a)] = a <= ndim ? b.at<int16_t>(40 + 2 * std::size_t(a)) : 1;
    for (int a = 1; a <= ndim; ++a)
        if (dim[std::size_t(a)] < 1)
            throw InputError(path + ": NIfTI size " + std::to_string(dim[std::size_t(a)]) +
                             " along dimension " + std::to_string(a) + " is not a positive number");
    long volumes = 1;
    for (int a = 4; a <= 7; ++a)
        volumes *= dim[std::size_t(a)];
    if (volumes > 1)
        throw InputError(path + ": a " + std::to_string(ndim) + "-D NIfTI image holding " +
                         std::to_string(volumes) + " volumes (" + std::to_string(dim[1]) + "x" +
                         std::to_string(dim[2]) + "x" + std::to_string(dim[3]) +
                         " each: time points or channels); ClearView shows one 3-D volume. "
                         "Save the volume you want on its own");

    const int datatype = b.at<int16_t>(70), bitpix = b.at<int16_t>(72);
    struct TypeInfo {
        int code, bits;
        VoxelType type;
    };
    static const TypeInfo kTypes[] = {{2, 8, VoxelType::UInt8},     {4, 16, VoxelType::Int16},
                                      {8, 32, VoxelType::Int32},    {16, 32, VoxelType::Float32},
                                      {64, 64, VoxelType::Float64}, {256, 8, VoxelType::Int8},
                                      {512, 16, VoxelType::UInt16}, {768, 32, VoxelType::UInt32},
                                      {1024, 64, VoxelType::Int64}, {1280, 64, VoxelType::UInt64}};
    const TypeInfo* type = nullptr;
    for (const TypeInfo& t : kTypes)
        if (t.code == datatype)
            type = &t;
    if (!type) {
        std::string what = "voxel type code " + std::to_string(datatype);
        if (datatype == 128 || datatype == 2304)
            what = "colour (RGB) voxels";
        else if (datatype == 32 || datatype == 1792 || datatype == 2048)
            what = "complex-valued voxels";
        else if (datatype == 1)
            what = "1-bit voxels";
        else if (datatype == 1536)
            what = "128-bit floating-point voxels";
        throw InputError(path + ": the NIfTI image holds " + what +
                         "; ClearView reads one scalar value per voxel "
                         "(8- to 64-bit integers or floating point)");
    }
    if (bitpix != type->bits)
        throw InputError(path + ": the NIfTI header contradicts itself: voxel type " +
                         std::to_string(datatype) + " has " + std::to_string(type->bits) +
                         " bits, bitpix says " + std::to_string(bitpix));

    const char* axes[] = {"x", "y", "z"};
    for (int a = 0; a < 3; ++a) {
        const double p = b.at<float>(76 + 4 * std::size_t(a + 1));
        // Axes beyond ndim carry no size; niftilib takes 1 mm for them.
        if (a + 1 > ndim) {
            h.pixdim[std::size_t(a)] = 1;
            continue;
        }
        if (!(p > 0) || !std::isfinite(p))
            throw InputError(path + ": the NIfTI voxel size along " + axes[a] + " (pixdim[" +
                             std::to_string(a + 1) + "]) is " + formatNumber(p) +
                             " mm, not a positive number");
        h.pixdim[std::size_t(a)] = p;
    }
    switch (b.at<uint8_t>(123) & 7) {
        case 1:
            h.unitMm = 1000;
            break;  // metres
        case 3:
            h.unitMm = 0.001;
            break;  // micrometres
        default:
            h.unitMm = 1;
            break;
    }

    const double voxOffset = b.at<float>(108);
    if (!std::isfinite(voxOffset) || voxOffset < 0 || voxOffset != std::floor(voxOffset) ||
        voxOffset > 1e15)
        throw InputError(path + ": the NIfTI data offset (vox_offset) " + formatNumber(voxOffset) +
                         " is not a byte offset");
    // Between the header and the data lie extensions, which niftilib reads whole: in a compressed
    // file nothing else bounds them.
    if (compressed && voxOffset > 352 + double(kMaxNiftiExtensionBytes))
        throw InputError(path + ": the NIfTI data offset (vox_offset) " + formatNumber(voxOffset) +
                         " leaves " + byteSize(std::uint64_t(voxOffset - 352)) +
                         " for header extensions, more than the " +
                         byteSize(kMaxNiftiExtensionBytes) + " this program reads");
    double slope = b.at<float>(112), inter = b.at<float>(116);
    if (!std::isfinite(slope) || slope == 0) {  // NIfTI: no scaling
        slope = 1;
        inter = 0;
    }
    if (!std::isfinite(inter))
        throw InputError(path + ": the NIfTI intercept (scl_inter) is not a number");

    // qform: quaternion, offset, qfac (pixdim[0]); as niftilib computes it.
    h.qform.code = b.at<int16_t>(252);
    h.sform.code = b.at<int16_t>(254);
    {
        double qb = b.at<float>(256), qc = b.at<float>(260), qd = b.at<float>(264);
        const Vec3 q{b.at<float>(268), b.at<float>(272), b.at<float>(276)};
        const double qfac = b.at<float>(76) < 0 ? -1 : 1;
        if (h.qform.code > 0) {
            if (!std::isfinite(qb) || !std::isfinite(qc) || !std::isfinite(qd) ||
                !std::isfinite(q.x) || !std::isfinite(q.y) || !std::isfinite(q.z))
                throw InputError(path +
                                 ": the NIfTI qform placement holds values that are not numbers");
            double qa = 1 - (qb * qb + qc * qc + qd * qd);
            if (qa < 1e-7) {
                const double n = std::sqrt(qb * qb + qc * qc + qd * qd);
                qa = 0;
                if (n > 0) {
                    qb /= n;
                    qc /= n;
                    qd /= n;
                }
            } else {
                qa = std::sqrt(qa);
            }
            Mat3 r;
            r.m = {{{qa * qa + qb * qb - qc * qc - qd * qd, 2 * (qb * qc - qa * qd),
                     2 * (qb * qd + qa * qc)},
                    {2 * (qb * qc + qa * qd), qa * qa + qc * qc - qb * qb - qd * qd,
                     2 * (qc * qd - qa * qb)},
                    {2 * (qb * qd - qa * qc), 2 * (qc * qd + qa * qb),
                     qa * qa + qd * qd - qc * qc - qb * qb}}};
            const Vec3 s{h.pixdim[0] * h.unitMm, h.pixdim[1] * h.unitMm,
                         h.pixdim[2] * h.unitMm * qfac};
            h.qform = toLps(h.qform.code, r * Mat3::diagonal(s), q * h.unitMm);
        }
    }
    if (h.sform.code > 0) {
        Mat3 m;
        Vec3 o;
        for (int r = 0; r < 3; ++r) {
            for (int c = 0; c < 3; ++c)
                m.m[std::size_t(r)][std::size_t(c)] =
                    b.at<float>(280 + 16 * std::size_t(r) + 4 * std::size_t(c)) * h.unitMm;
            o[r] = b.at<float>(280 + 16 * std::size_t(r) + 12) * h.unitMm;
        }
        for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 3; ++c)
                if (!std::isfinite(m.m[std::size_t(r)][std::size_t(c)]) || !std::isfinite(o[r]))
                    throw InputError(
                        path + ": the NIfTI sform placement holds values that are not numbers");
        const double det = determinant(m);
        if (!(std::abs(det) > 0) || !std::isfinite(det))
            throw InputError(
                path + ": the NIfTI sform placement is degenerate (its axes are zero or parallel)");
        h.sform = toLps(h.sform.code, m, o);
    }

    VoxelData& d = h.data;
    d.dims = {std::size_t(dim[1]), std::size_t(dim[2]), std::size_t(dim[3])};
    d.type = type->type;
    d.bigEndian =
        swap ? !(std::endian::native == std::endian::big) : std::endian::native == std::endian::big;
    d.slope = slope;
    d.intercept = inter;
    VoxelPart part;
    part.file = path;
    // niftilib reads a single-file NIfTI's data no earlier than just after the header.
    const std::uint64_t start = std::max<std::uint64_t>(std::uint64_t(voxOffset), 352);
    if (compressed) {
        part.encoding = VoxelPart::Encoding::Compressed;
        part.skipDecoded = start;
    } else {
        part.offset = start;
    }
    d.parts.push_back(part);
    return h;
}

double niftiPlacementDisagreementMm(const NiftiHeader& h) {
    if (h.qform.code <= 0 || h.sform.code <= 0)
        return 0;
    double worst = 0;
    const auto& d = h.data.dims;
    for (int n = 0; n < 8; ++n) {
        const Vec3 c{(n & 1) ? d[0] - 1.0 : 0.0, (n & 2) ? d[1] - 1.0 : 0.0,
                     (n & 4) ? d[2] - 1.0 : 0.0};
        const Vec3 a = h.qform.matrix * c + h.qform.offset, s = h.sform.matrix * c + h.sform.offset;
        worst = std::max(worst, length(a - s));
    }
    return worst;
}

}  // namespace clearview::io
