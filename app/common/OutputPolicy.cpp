#include "app/common/OutputPolicy.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cctype>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <set>
#include <sstream>

#include "core/Error.h"

namespace clearview::app {

namespace fs = std::filesystem;

namespace {

// At most `limit` bytes of a regular file; empty for anything else (a pipe is never opened for
// blocking reads).
std::string headOf(const std::string& path, std::size_t limit) {
    const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0)
        return {};
    struct stat st {};
    std::string text;
    if (::fstat(fd, &st) == 0 && S_ISREG(st.st_mode)) {
        text.resize(limit);
        std::size_t got = 0;
        while (got < limit) {
            const ssize_t n = ::read(fd, text.data() + got, limit - got);
            if (n <= 0)
                break;
            got += std::size_t(n);
        }
        text.resize(got);
    }
    ::close(fd);
    return text;
}

std::string trim(std::string s) {
    while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back())))
        s.pop_back();
    std::size_t b = 0;
    while (b < s.size() && std::isspace(static_cast<unsigned char>(s[b])))
        ++b;
    return s.substr(b);
}

// "slice%03d.raw 1 93 1" -> the names, with only %d, %Nd and %0Nd understood (a header's
// pattern is never a format string); empty for anything else or more than `cap` names.
std::vector<std::string> expandPattern(const std::string& value, std::size_t cap) {
    std::istringstream in(value);
    std::string pattern;
    long long first = 0, last = 0, step = 0;
    if (!(in >> pattern >> first >> last >> step) || step == 0)
        return {};
    const std::size_t pct = pattern.find('%');
    if (pct == std::string::npos || pattern.find('%', pct + 1) != std::string::npos)
        return {};
    std::size_t end = pct + 1;
    const bool zero = end < pattern.size() && pattern[end] == '0';
    if (zero)
        ++end;
    int width = 0;
    while (end < pattern.size() && std::isdigit(static_cast<unsigned char>(pattern[end])) &&
           width < 100)
        width = width * 10 + (pattern[end++] - '0');
    if (end >= pattern.size() || pattern[end] != 'd')
        return {};
    std::vector<std::string> out;
    for (long long n = first; step > 0 ? n <= last : n >= last; n += step) {
        if (out.size() >= cap)
            return {};
        std::string digits = std::to_string(n < 0 ? -n : n);
        const std::size_t w =
            std::size_t(width) > digits.size() + (n < 0) ? std::size_t(width) - (n < 0) : 0;
        if (w > digits.size())
            digits.insert(0, w - digits.size(), zero ? '0' : ' ');
        if (n < 0)
            digits.insert(0, "-");
        out.push_back(pattern.substr(0, pct) + digits + pattern.substr(end + 1));
    }
    return out;
}

}  // namespace

std::vector<std::string> volumeDataFiles(const std::string& headerPath) {
    const std::string text = headOf(headerPath, std::size_t{64} * 1024);
    if (text.empty())
        return {};
    const bool nrrd = text.rfind("NRRD", 0) == 0;
    std::vector<std::string> lines;
    {
        std::istringstream in(text);
        for (std::string line; std::getline(in, line);) {
            if (nrrd && trim(line).empty())
                break;  // the header ends at the first blank line
            lines.push_back(line);
        }
    }
    std::vector<std::string> names;
    for (std::size_t i = 0; i < lines.size(); ++i) {
        std::string value;
        if (nrrd) {
            for (const char* key : {"data file:", "datafile:"})
                if (lines[i].rfind(key, 0) == 0)
                    value = trim(lines[i].substr(std::strlen(key)));
        } else {
            const std::size_t eq = lines[i].find('=');
            if (eq != std::string::npos && trim(lines[i].substr(0, eq)) == "ElementDataFile")
                value = trim(lines[i].substr(eq + 1));
        }
        if (value.empty() || value == "LOCAL")
            continue;
        if (value.rfind("LIST", 0) == 0) {
            // The names follow, one or more a line, to the end of the header.
            for (std::size_t k = i + 1; k < lines.size() && names.size() < 100000; ++k) {
                std::istringstream in(lines[k]);
                for (std::string n; in >> n;)
                    names.push_back(n);
            }
            break;
        }
        if (value.find('%') != std::string::npos) {
            for (std::string& n : expandPattern(value, 100000))
                names.push_back(std::move(n));
        } else {
            names.push_back(value);
        }
    }
    std::vector<std::string> out;
    out.reserve(names.size());
    const fs::path folder = fs::absolute(headerPath).parent_path();
    for (const std::string& n : names)
        out.push_back(fs::path(n).is_absolute() ? n : (folder / n).string());
    return out;
}

ProtectedPaths runInputs(const StudyRequest& request, const Study* study,
                         const render::ViewSettings& view, const std::vector<ProtectedPath>& more) {
    ProtectedPaths p;
    StudyRequest r = request;
    try {
        r = resolveSample(request);
    } catch (const std::exception&) {
        // An unknown sample name: nothing was read from it.
    }
    auto file = [&p](const std::string& path, const std::string& what) {
        if (!path.empty())
            p.files.push_back({path, what});
    };
    file(r.volumeFile, "the volume");
    for (const std::string& f : volumeDataFiles(r.volumeFile))
        file(f, "a data file of the volume");
    file(r.labelsFile, "the label map");
    for (const std::string& f : volumeDataFiles(r.labelsFile))
        file(f, "a data file of the label map");
    file(r.labelNames, "the label-names file");
    file(r.madeSegmentsFile, "the session's made segments");
    if (!r.dicomFolder.empty())
        p.folders.push_back({r.dicomFolder, "the DICOM folder"});
    if (study) {
        for (const std::string& f : study->inputFolders)
            p.folders.push_back({f, "the DICOM folder"});
        std::set<std::string> seriesFolders;
        for (const std::string& f : study->volume.study.files) {
            file(f, "a slice of the DICOM series");
            seriesFolders.insert(fs::absolute(f).parent_path().string());
        }
        for (const std::string& f : seriesFolders)
            p.folders.push_back({f, "the DICOM series folder"});
    }
    for (const render::Layer& l : view.layers) {
        if (l.source == render::LayerSource::Mesh)
            file(l.meshPath, "the mesh file of a layer");
        std::error_code ec;
        if (l.source == render::LayerSource::Volume && !l.transferFunction.empty() &&
            fs::exists(l.transferFunction, ec))
            file(l.transferFunction, "the transfer-function file of a layer");
    }
    for (const ProtectedPath& m : more)
        file(m.path, m.what);
    return p;
}

void checkOutputPath(const std::string& path, const ProtectedPaths& inputs, bool overwrite) {
    checkOutputFile(path, overwrite, inputs);
}

void writeOutput(const std::string& path, const ProtectedPaths& inputs, bool overwrite,
                 const std::function<void(const std::string& temporary)>& write) {
    OutputFiles out(overwrite, inputs);
    out.stage(path);
    out.write(path, write);
    out.commit();
}

}  // namespace clearview::app
