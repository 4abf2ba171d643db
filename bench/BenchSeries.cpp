#include "BenchSeries.h"

#include <dcmtk/config/osconfig.h>
#include <dcmtk/dcmdata/dctk.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <stdexcept>
#include <utility>
#include <vector>

namespace clearview::bench {

namespace fs = std::filesystem;

namespace {

std::string number(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.6g", v);
    return buf;
}

// The phantom's slices in the order of their z positions.
std::vector<fs::path> phantomSlices(const std::string& sharedData) {
    const fs::path folder = fs::path(sharedData) / "ct/philips-phantom-5mm";
    std::vector<std::pair<double, fs::path>> byZ;
    for (const auto& e : fs::directory_iterator(folder)) {
        if (e.path().filename() == "DIRFILE")
            continue;
        DcmFileFormat ff;
        Float64 z = 0;
        if (ff.loadFile(e.path().c_str()).bad() ||
            ff.getDataset()->findAndGetFloat64(DCM_ImagePositionPatient, z, 2).bad())
            throw std::runtime_error("cannot read the phantom slice " + e.path().string());
        byZ.emplace_back(z, e.path());
    }
    if (byZ.empty())
        throw std::runtime_error("no phantom slices in " + folder.string());
    std::sort(byZ.begin(), byZ.end());
    std::vector<fs::path> slices;
    for (auto& [z, p] : byZ)
        slices.push_back(std::move(p));
    return slices;
}

}  // namespace

bool writePhantomSeries(const fs::path& dir, const std::string& sharedData,
                        const PhantomSeries& plan) {
    if (fs::exists(dir / "done"))
        return false;
    fs::create_directories(dir);
    const std::vector<fs::path> sources = phantomSlices(sharedData);
    char series[100];
    dcmGenerateUniqueIdentifier(series, SITE_SERIES_UID_ROOT);
    DcmFileFormat ff;
    std::size_t loaded = sources.size();
    for (int k = 0; k < plan.slices; ++k) {
        const std::size_t source = plan.stretch
                                       ? std::size_t(k) * sources.size() / std::size_t(plan.slices)
                                       : std::size_t(k) % sources.size();
        if (source != loaded) {
            if (ff.loadFile(sources[source].c_str()).bad() || ff.loadAllDataIntoMemory().bad())
                throw std::runtime_error("cannot read the phantom slice " +
                                         sources[source].string());
            loaded = source;
        }
        DcmDataset* ds = ff.getDataset();
        char sop[100];
        dcmGenerateUniqueIdentifier(sop, SITE_INSTANCE_UID_ROOT);
        const std::string z = number(plan.firstZ + plan.sliceMm * k);
        ds->putAndInsertString(DCM_SeriesInstanceUID, series);
        ds->putAndInsertString(DCM_SOPInstanceUID, sop);
        ds->putAndInsertString(DCM_ImagePositionPatient, ("-115.5\\-1.85\\" + z).c_str());
        ds->putAndInsertString(DCM_ImageOrientationPatient, "1\\0\\0\\0\\1\\0");
        ds->putAndInsertString(DCM_InstanceNumber, std::to_string(k + 1).c_str());
        ds->putAndInsertString(DCM_SliceLocation, z.c_str());
        ds->putAndInsertString(DCM_SliceThickness, number(plan.sliceMm).c_str());
        ff.getMetaInfo()->putAndInsertString(DCM_MediaStorageSOPInstanceUID, sop);
        char name[32];
        std::snprintf(name, sizeof name, "IM%05d.dcm", k);
        if (ff.saveFile((dir / name).c_str(), EXS_LittleEndianExplicit).bad())
            throw std::runtime_error("cannot write " + (dir / name).string());
    }
    std::ofstream(dir / "done") << "ok\n";
    return true;
}

}  // namespace clearview::bench
