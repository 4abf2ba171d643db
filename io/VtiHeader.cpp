#include "io/VtiHeader.h"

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
#include "io/Base64.h"
#include "io/ImageHeaders.h"

namespace clearview::io {

namespace {

struct Tag {
    std::string name;
    std::map<std::string, std::string> attributes;
    std::size_t begin = 0, end = 0;  // '<' and one past '>'
    bool closing = false, selfClosing = false;
};

// The next element tag at or after `pos` (comments, processing instructions skipped); false at
// the end of the text.
bool nextTag(const std::string& xml, std::size_t& pos, Tag& tag, const std::string& path) {
    while (true) {
        const std::size_t lt = xml.find('<', pos);
        if (lt == std::string::npos)
            return false;
        if (xml.compare(lt, 4, "<!--") == 0) {
            const std::size_t e = xml.find("-->", lt + 4);
            if (e == std::string::npos)
                return false;
            pos = e + 3;
            continue;
        }
        if (xml.compare(lt, 2, "<?") == 0 || xml.compare(lt, 2, "<!") == 0) {
            const std::size_t e = xml.find('>', lt);
            if (e == std::string::npos)
                return false;
            pos = e + 1;
            continue;
        }
        tag = Tag{};
        tag.begin = lt;
        std::size_t i = lt + 1;
        if (i < xml.size() && xml[i] == '/') {
            tag.closing = true;
            ++i;
        }
        while (i < xml.size() &&
               (std::isalnum(static_cast<unsigned char>(xml[i])) || xml[i] == '_' || xml[i] == ':'))
            tag.name += xml[i++];
        if (tag.name.empty())
            throw InputError(path + ": the VTK XML file is malformed near byte " +
                             std::to_string(lt));
        while (true) {
            while (i < xml.size() && std::isspace(static_cast<unsigned char>(xml[i])))
                ++i;
            if (i >= xml.size())
                throw InputError(path + ": the VTK XML file ends inside a tag");
            if (xml[i] == '>') {
                ++i;
                break;
            }
            if (xml[i] == '/' && i + 1 < xml.size() && xml[i + 1] == '>') {
                tag.selfClosing = true;
                i += 2;
                break;
            }
            std::string key;
            while (i < xml.size() && !std::isspace(static_cast<unsigned char>(xml[i])) &&
                   xml[i] != '=' && xml[i] != '>' && xml[i] != '/')
                key += xml[i++];
            while (i < xml.size() && std::isspace(static_cast<unsigned char>(xml[i])))
                ++i;
            if (key.empty() || i >= xml.size() || xml[i] != '=')
                throw InputError(path + ": the VTK XML file is malformed in the <" + tag.name +
                                 "> tag");
            ++i;
            while (i < xml.size() && std::isspace(static_cast<unsigned char>(xml[i])))
                ++i;
            if (i >= xml.size() || (xml[i] != '"' && xml[i] != '\''))
                throw InputError(path + ": the VTK XML file is malformed in the <" + tag.name +
                                 "> tag");
            const char quote = xml[i++];
            const std::size_t close = xml.find(quote, i);
            if (close == std::string::npos)
                throw InputError(path + ": the VTK XML file ends inside a tag");
            if (tag.attributes.size() < 100)
                tag.attributes[key] = xml.substr(i, std::min<std::size_t>(close - i, 4096));
            i = close + 1;
        }
        tag.end = i;
        pos = i;
        return true;
    }
}

std::string attribute(const Tag& t, const std::string& key, const std::string& fallback = "") {
    const auto it = t.attributes.find(key);
    return it == t.attributes.end() ? fallback : it->second;
}

}  // namespace

VtiHeader parseVtiHeader(const std::string& xml, const std::string& path) {
    VtiHeader h;
    std::size_t pos = 0;
    Tag tag;
    bool haveFile = false, haveImage = false, havePiece = false, inPointData = false;
    int pieces = 0;
    std::string scalarsName;
    std::vector<std::string> pointArrays;
    struct ArrayInfo {
        Tag tag;
        std::size_t textBegin, textEnd;
    };
    std::vector<ArrayInfo> arrays;
    while (nextTag(xml, pos, tag, path)) {
        if (tag.closing) {
            if (tag.name == "PointData")
                inPointData = false;
            if (tag.name == "ImageData")
                break;
            continue;
        }
        if (tag.name == "VTKFile") {
            haveFile = true;
            if (attribute(tag, "type") != "ImageData")
                throw InputError(path + ": a VTK XML \"" + shownValue(attribute(tag, "type")) +
                                 "\" file, not an image (ImageData)");
            const std::string order = attribute(tag, "byte_order", "LittleEndian");
            if (order != "LittleEndian" && order != "BigEndian")
                throw InputError(path + ": VTK byte_order \"" + shownValue(order) +
                                 "\" is not known");
            h.bigEndian = order == "BigEndian";
            const std::string header = attribute(tag, "header_type", "UInt32");
            if (header != "UInt32" && header != "UInt64")
                throw InputError(path + ": VTK header_type \"" + shownValue(header) +
                                 "\" is not known");
            h.header64 = header == "UInt64";
            const std::string compressor = attribute(tag, "compressor");
            if (!compressor.empty() && compressor != "vtkZLibDataCompressor")
                throw InputError(path + ": compressed with " + shownValue(compressor) +
                                 ", which this program does not read (zlib or none)");
            h.compressed = !compressor.empty();
        } else if (tag.name == "ImageData") {
            if (!haveFile)
                throw InputError(path + ": not a VTK XML file (no VTKFile element)");
            haveImage = true;
            const std::vector<double> e = numbersIn(attribute(tag, "WholeExtent"));
            if (e.size() != 6)
                throw InputError(path + ": the VTK image has no valid WholeExtent");
            for (int a = 0; a < 6; ++a) {
                if (!(std::abs(e[std::size_t(a)]) <= 1e12) ||
                    e[std::size_t(a)] != std::floor(e[std::size_t(a)]))
                    throw InputError(path + ": the VTK image's WholeExtent \"" +
                                     shownValue(attribute(tag, "WholeExtent")) + "\" is not valid");
                h.wholeExtent[std::size_t(a)] = (long long)e[std::size_t(a)];
            }
            for (int a = 0; a < 3; ++a)
                if (h.wholeExtent[std::size_t(2 * a + 1)] < h.wholeExtent[std::size_t(2 * a)])
                    throw InputError(path + ": the VTK image's WholeExtent \"" +
                                     shownValue(attribute(tag, "WholeExtent")) +
                                     "\" holds no voxels");
            const std::vector<double> o = numbersIn(attribute(tag, "Origin", "0 0 0"));
            const std::vector<double> s = numbersIn(attribute(tag, "Spacing", "1 1 1"));
            if (o.size() != 3 || s.size() != 3)
                throw InputError(path +
                                 ": the VTK image's Origin or Spacing does not hold 3 numbers");
            h.origin = {o[0], o[1], o[2]};
            h.spacing = {s[0], s[1], s[2]};
            h.directionGiven = tag.attributes.count("Direction") > 0;
            if (const std::string dir = attribute(tag, "Direction"); !dir.empty()) {
                const std::vector<double> m = numbersIn(dir);
                if (m.size() != 9)
                    throw InputError(path + ": the VTK image's Direction does not hold 9 numbers");
                for (int r = 0; r < 3; ++r)
                    for (int c = 0; c < 3; ++c)
                        h.direction.m[std::size_t(r)][std::size_t(c)] = m[std::size_t(3 * r + c)];
            }
        } else if (tag.name == "Piece") {
            if (!haveImage)
                throw InputError(path + ": the VTK file has a Piece outside its ImageData");
            if (++pieces > 1)
                throw InputError(path +
                                 ": the VTK image is stored in several pieces, which this program "
                                 "does not read");
            havePiece = true;
            const std::vector<double> e = numbersIn(attribute(tag, "Extent"));
            for (int a = 0; a < 6 && e.size() == 6; ++a)
                if (e[std::size_t(a)] != double(h.wholeExtent[std::size_t(a)]))
                    throw InputError(path +
                                     ": the VTK image's piece covers only part of its WholeExtent, "
                                     "which this program does not read");
            if (e.size() != 6)
                throw InputError(path + ": the VTK image's Piece has no valid Extent");
        } else if (tag.name == "PointData") {
            inPointData = !tag.selfClosing;
            scalarsName = attribute(tag, "Scalars");
        } else if (tag.name == "DataArray" && inPointData && havePiece) {
            ArrayInfo a{tag, tag.end, tag.end};
            if (!tag.selfClosing) {
                const std::size_t close = xml.find("</DataArray>", tag.end);
                if (close == std::string::npos)
                    throw InputError(path + ": the VTK file ends inside a DataArray");
                a.textEnd = close;
                pos = close;
            }
            arrays.push_back(a);
        } else if (tag.name == "AppendedData") {
            break;
        }
    }
    if (!haveFile)
        throw InputError(path + ": not a VTK XML file (no VTKFile element)");
    if (!haveImage)
        throw InputError(path + ": the VTK file holds no ImageData element");
    const ArrayInfo* chosen = nullptr;
    for (const ArrayInfo& a : arrays)
        if (!scalarsName.empty() && attribute(a.tag, "Name") == scalarsName)
            chosen = &a;
    if (!chosen && scalarsName.empty() && arrays.size() == 1)
        chosen = &arrays.front();
    if (!chosen)
        throw InputError(
            path +
            ": the VTK image holds no scalar values (no point data array named as its scalars)");
    const Tag& t = chosen->tag;
    h.scalars = attribute(t, "Name");
    const std::string comps = attribute(t, "NumberOfComponents", "1");
    if (trim(comps) != "1")
        throw InputError(path + ": the VTK image holds " + shownValue(comps) +
                         " values per voxel (colour or vector data); "
                         "ClearView reads one scalar value per voxel");
    static const std::pair<const char*, VoxelType> kTypes[] = {
        {"Int8", VoxelType::Int8},       {"UInt8", VoxelType::UInt8},
        {"Int16", VoxelType::Int16},     {"UInt16", VoxelType::UInt16},
        {"Int32", VoxelType::Int32},     {"UInt32", VoxelType::UInt32},
        {"Int64", VoxelType::Int64},     {"UInt64", VoxelType::UInt64},
        {"Float32", VoxelType::Float32}, {"Float64", VoxelType::Float64},
        {"Char", VoxelType::Int8},       {"UChar", VoxelType::UInt8},
        {"Short", VoxelType::Int16},     {"UShort", VoxelType::UInt16},
        {"Int", VoxelType::Int32},       {"UInt", VoxelType::UInt32},
        {"Float", VoxelType::Float32},   {"Double", VoxelType::Float64}};
    const std::string type = attribute(t, "type");
    bool known = false;
    for (const auto& [name, vt] : kTypes)
        if (type == name) {
            h.type = vt;
            known = true;
        }
    if (!known)
        throw InputError(path + ": VTK array type \"" + shownValue(type) +
                         "\" is not a voxel type this program reads");
    h.format = attribute(t, "format", "ascii");
    if (h.format != "ascii" && h.format != "binary" && h.format != "appended")
        throw InputError(path + ": VTK array format \"" + shownValue(h.format) + "\" is not known");
    h.textBegin = chosen->textBegin;
    h.textEnd = chosen->textEnd;
    if (h.format == "appended") {
        const std::vector<double> off = numbersIn(attribute(t, "offset"));
        if (off.size() != 1 || !(off[0] >= 0 && off[0] <= 1e15) || off[0] != std::floor(off[0]))
            throw InputError(path + ": the VTK array's appended data offset is not valid");
        h.arrayOffset = std::uint64_t(off[0]);
        // <AppendedData encoding="raw|base64"> _DATA
        std::size_t p = pos;
        Tag app;
        bool haveAppended = tag.name == "AppendedData" && !tag.closing;
        if (haveAppended)
            app = tag;
        while (!haveAppended && nextTag(xml, p, app, path))
            if (app.name == "AppendedData" && !app.closing)
                haveAppended = true;
        if (!haveAppended)
            throw InputError(
                path + ": the VTK array's data are appended, but the file has no AppendedData");
        h.appendedEncoding = attribute(app, "encoding", "raw");
        if (h.appendedEncoding != "raw" && h.appendedEncoding != "base64")
            throw InputError(path + ": VTK appended data encoding \"" +
                             shownValue(h.appendedEncoding) + "\" is not known");
        const std::size_t underscore = xml.find('_', app.end);
        if (underscore == std::string::npos)
            throw InputError(path + ": the VTK appended data has no start mark ('_')");
        for (std::size_t k = app.end; k < underscore; ++k)
            if (!std::isspace(static_cast<unsigned char>(xml[k])))
                throw InputError(path + ": the VTK appended data has no start mark ('_')");
        h.appendedBegin = underscore + 1;
    }
    return h;
}

namespace {

// Reads `n` bytes at `offset` of the file (or of `bytes`); fewer at the end.
std::string bytesAt(const std::string& path, const std::shared_ptr<const std::string>& bytes,
                    std::uint64_t offset, std::size_t n) {
    if (bytes)
        return offset < bytes->size() ? bytes->substr(std::size_t(offset), n) : std::string();
    InputFile f(path, "a VTK image");
    if (offset >= f.size())
        return {};
    f.seek(offset);
    std::string out(std::size_t(std::min<std::uint64_t>(n, f.size() - offset)), '\0');
    out.resize(f.read(out.data(), out.size()));
    return out;
}

std::uint64_t headerWord(const std::string& b, std::size_t at, bool wide, bool bigEndian) {
    unsigned char raw[8] = {};
    const std::size_t n = wide ? 8 : 4;
    std::memcpy(raw, b.data() + at, n);
    if (bigEndian)
        std::reverse(raw, raw + n);
    std::uint64_t v = 0;
    for (std::size_t k = 0; k < n; ++k)
        v |= std::uint64_t(raw[k]) << (8 * k);
    return v;
}

}  // namespace

VoxelData vtiVoxelData(const VtiHeader& h, const std::string& path, std::uint64_t fileSize,
                       const std::shared_ptr<const std::string>& fileBytes) {
    VoxelData d;
    d.dims = h.dims();
    d.type = h.type;
    d.bigEndian = h.bigEndian;
    const std::uint64_t need = d.bytes();
    const std::size_t word = h.header64 ? 8 : 4;

    if (h.format == "ascii") {
        if (!fileBytes)
            throw InputError(path + ": internal: the text of the VTK image is not at hand");
        VoxelPart p;
        p.bytes = fileBytes;
        p.offset = h.textBegin;
        p.length = h.textEnd - h.textBegin;
        p.encoding = VoxelPart::Encoding::Text;
        if (p.length == 0)
            throw InputError(path + ": the VTK image's array holds no values");
        d.parts.push_back(p);
        return d;
    }
    // The stored bytes of the array: `source` from `start` (base64 decoded into memory first).
    std::shared_ptr<const std::string> source = fileBytes;
    std::uint64_t start = 0, end = fileSize;
    if (h.format == "binary" || h.appendedEncoding == "base64") {
        if (!fileBytes)
            throw InputError(path + ": internal: the text of the VTK image is not at hand");
        std::size_t from = h.format == "binary" ? std::size_t(h.textBegin)
                                                : std::size_t(h.appendedBegin + h.arrayOffset);
        std::size_t to = h.format == "binary" ? std::size_t(h.textEnd) : fileBytes->size();
        if (from > fileBytes->size())
            throw InputError(path +
                             ": the VTK array's data offset lies beyond the end of the file");
        if (h.format != "binary") {  // appended base64: up to the closing tag
            const std::size_t close = fileBytes->find('<', from);
            if (close != std::string::npos)
                to = close;
            const std::size_t underscore = fileBytes->find('_', from);
            if (underscore != std::string::npos && underscore < to)
                to = underscore;
        }
        source = std::make_shared<const std::string>(
            decodeBase64(fileBytes->data() + from, to - from, path));
        start = 0;
        end = source->size();
    } else {
        start = h.appendedBegin + h.arrayOffset;
        if (start > fileSize)
            throw InputError(path +
                             ": the VTK array's data offset lies beyond the end of the file");
    }
    auto read = [&](std::uint64_t at, std::size_t n) {
        if (at > end || end - at < n)
            throw InputError(
                path +
                ": the VTK image's data are cut short (a block header lies beyond the file's end)");
        std::string b = bytesAt(path, source, at, n);
        if (b.size() < n)
            throw InputError(path + ": the VTK image's data are cut short");
        return b;
    };

    if (!h.compressed) {
        const std::uint64_t count = headerWord(read(start, word), 0, h.header64, h.bigEndian);
        if (count < need)
            throw InputError(path + ": the VTK image's data hold " + std::to_string(count) +
                             " bytes; its extent declares " + voxelSize(d.dims) + " of " +
                             nameOf(d.type) + " (" + std::to_string(need) + " bytes)");
        VoxelPart p;
        if (source)
            p.bytes = source;
        else
            p.file = path;
        p.offset = start + word;
        p.length = need;
        if (p.offset > end || end - p.offset < need)
            throw InputError(path + ": the VTK image's data end early: " +
                             std::to_string(end - std::min(end, p.offset)) + " of the " +
                             std::to_string(need) + " bytes its extent declares are in the file");
        d.parts.push_back(p);
        return d;
    }
    // Compressed: [blocks][block size][last block size][compressed size of each block], then the
    // blocks.
    const std::string head = read(start, 3 * word);
    const std::uint64_t blocks = headerWord(head, 0, h.header64, h.bigEndian);
    const std::uint64_t blockSize = headerWord(head, word, h.header64, h.bigEndian);
    const std::uint64_t lastSize = headerWord(head, 2 * word, h.header64, h.bigEndian);
    if (blocks == 0 || blockSize == 0 || blocks > (end - start) / word || lastSize > blockSize)
        throw InputError(path + ": the VTK image's compression header is damaged (" +
                         std::to_string(blocks) + " blocks of " + std::to_string(blockSize) +
                         " bytes)");
    const double total =
        double(blocks - 1) * double(blockSize) + double(lastSize ? lastSize : blockSize);
    if (total < double(need))
        throw InputError(path + ": the VTK image's compressed data inflate to " +
                         std::to_string(std::uint64_t(total)) + " bytes; its extent declares " +
                         voxelSize(d.dims) + " of " + nameOf(d.type) + " (" + std::to_string(need) +
                         " bytes)");
    if (total > double(need))
        throw InputError(path + ": the VTK image's compressed data claim " +
                         byteSize(std::uint64_t(std::min(total, 1e18))) +
                         ", far more than its extent declares (" + std::to_string(need) +
                         " bytes)");
    const std::string sizes = read(start + 3 * word, std::size_t(blocks) * word);
    std::uint64_t at = start + 3 * word + blocks * word;
    for (std::uint64_t b = 0; b < blocks; ++b) {
        const std::uint64_t c = headerWord(sizes, std::size_t(b) * word, h.header64, h.bigEndian);
        if (c == 0 || at > end || c > end - at)
            throw InputError(path + ": the VTK image's compressed block " + std::to_string(b + 1) +
                             " of " + std::to_string(blocks) + " lies beyond the end of the file");
        VoxelPart p;
        if (source)
            p.bytes = source;
        else
            p.file = path;
        p.offset = at;
        p.length = c;
        p.encoding = VoxelPart::Encoding::Compressed;
        p.inflatedLength = b + 1 < blocks || lastSize == 0 ? blockSize : lastSize;
        d.parts.push_back(p);
        at += c;
    }
    return d;
}

}  // namespace clearview::io
