#include "support/HostileDicom.h"

#include <dcmtk/config/osconfig.h>
#include <dcmtk/dcmdata/dctk.h>

#include <algorithm>
#include <cstdio>
#include <stdexcept>

#include "support/ImageCompare.h"

namespace clearview::test::dicom {

namespace fs = std::filesystem;

fs::path copyOfSeries(const fs::path& to, const std::string& shared, std::size_t count) {
    fs::create_directories(to);
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(sharedData(shared)))
        if (e.path().filename() != "DIRFILE" &&
            e.path().filename().string().rfind("LICENSE", 0) != 0)
            files.push_back(e.path());
    std::sort(files.begin(), files.end());
    if (count)
        files.resize(std::min(count, files.size()));
    for (const fs::path& f : files) {
        fs::copy_file(f, to / f.filename(), fs::copy_options::overwrite_existing);
        fs::permissions(to / f.filename(), fs::perms::owner_write, fs::perm_options::add);
    }
    return to;
}

std::vector<fs::path> slicesOf(const fs::path& folder) {
    std::vector<fs::path> out;
    for (const auto& e : fs::directory_iterator(folder))
        if (e.is_regular_file())
            out.push_back(e.path());
    std::sort(out.begin(), out.end());
    return out;
}

void modify(const fs::path& file, const std::function<void(DcmDataset&)>& change,
            const fs::path& to) {
    OFLog::configure(OFLogger::FATAL_LOG_LEVEL);
    DcmFileFormat ff;
    if (!ff.loadFile(file.c_str()).good() || !ff.loadAllDataIntoMemory().good())
        throw std::runtime_error(file.string() + ": DCMTK cannot load it");
    change(*ff.getDataset());
    const fs::path target = to.empty() ? file : to;
    const OFCondition saved = ff.saveFile(target.c_str(), EXS_Unknown);
    if (!saved.good())
        throw std::runtime_error(target.string() + ": " + saved.text());
}

void modifyAll(const fs::path& folder, const std::function<void(DcmDataset&)>& change) {
    for (const fs::path& f : slicesOf(folder))
        modify(f, change);
}

namespace {

// "x\y\z" with the x of the slice's position moved by dx mm.
void moveSideways(DcmDataset& ds, double dx) {
    double p[3] = {0, 0, 0};
    for (int a = 0; a < 3; ++a)
        ds.findAndGetFloat64(DCM_ImagePositionPatient, p[a], unsigned(a));
    char s[160];
    std::snprintf(s, sizeof s, "%.6f\\%.6f\\%.6f", p[0] + dx, p[1], p[2]);
    ds.putAndInsertString(DCM_ImagePositionPatient, s);
}

}  // namespace

std::vector<HostileSeries> hostileSeries(const fs::path& dir) {
    std::vector<HostileSeries> out;
    auto series = [&](const std::string& name, std::vector<std::string> words,
                      const std::string& shared = "ct/philips-phantom-5mm",
                      std::size_t count = 0) -> fs::path {
        fs::path d = copyOfSeries(dir / name, shared, count);
        out.push_back({d, std::move(words)});
        return d;
    };
    const fs::path nan = series("orientation-nan", {"I100", "Image Orientation (Patient)"});
    modify(nan / "I100", [](DcmDataset& ds) {
        ds.putAndInsertString(DCM_ImageOrientationPatient, "nan\\0\\0\\0\\1\\0");
    });
    modifyAll(series("orientation-zeros", {"is not two unit vectors"}), [](DcmDataset& ds) {
        ds.putAndInsertString(DCM_ImageOrientationPatient, "0\\0\\0\\0\\0\\0");
    });
    modifyAll(series("orientation-skew", {"is not two perpendicular directions"}),
              [](DcmDataset& ds) {
                  ds.putAndInsertString(DCM_ImageOrientationPatient, "1\\0\\0\\0.5\\0.8660254\\0");
              });
    modify(series("sideways", {"I100", "lies 100.0 mm off the line"}) / "I100",
           [](DcmDataset& ds) { moveSideways(ds, 100); });
    modify(series("far", {"I100", "more than 100 m"}) / "I100", [](DcmDataset& ds) {
        ds.putAndInsertString(DCM_ImagePositionPatient, "1e308\\-1.85\\741.21");
    });
    modifyAll(series("one-place", {"all 28 slices lie at one position"}), [](DcmDataset& ds) {
        ds.putAndInsertString(DCM_ImagePositionPatient, "-115.5\\-1.85\\696.21");
    });
    modify(series("no-position", {"I50", "no Image Position (Patient)"}) / "I50",
           [](DcmDataset& ds) { ds.findAndDeleteElement(DCM_ImagePositionPatient); });
    // Two JPEG 2000 slices claiming 30000x30000 pixels: refused before anything is decoded.
    modifyAll(series("j2k-30000", {"30000x30000", "is 512x512"}, "ct/totalseg-abdomen-j2k", 2),
              [](DcmDataset& ds) {
                  ds.putAndInsertUint16(DCM_Rows, 30000);
                  ds.putAndInsertUint16(DCM_Columns, 30000);
              });
    return out;
}

}  // namespace clearview::test::dicom
