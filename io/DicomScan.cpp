#include "io/DicomScan.h"

#include <dcmtk/config/osconfig.h>
#include <dcmtk/dcmdata/dctk.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <tuple>

#include "io/DicomFile.h"
#include "io/LibraryLogs.h"
#include "io/data/Error.h"

namespace cv::io {

namespace fs = std::filesystem;

namespace {

std::string text(DcmDataset* ds, const DcmTagKey& key) {
    OFString s;
    if (ds->findAndGetOFStringArray(key, s).good()) return s.c_str();
    return {};
}

// The DICOM Part 10 magic: "DICM" after a 128-byte preamble.
bool hasDicomMagic(const fs::path& p) {
    std::FILE* f = std::fopen(p.string().c_str(), "rb");
    if (!f) return false;
    char magic[4] = {};
    const bool ok = std::fseek(f, 128, SEEK_SET) == 0 && std::fread(magic, 1, 4, f) == 4;
    std::fclose(f);
    return ok && std::equal(magic, magic + 4, "DICM");
}

bool hidden(const fs::path& p) {
    const std::string name = p.filename().string();
    return !name.empty() && name[0] == '.';
}

}  // namespace

std::string FolderScan::notice(const std::string& folder) const {
    if (skippedFiles == 0) return {};
    std::string examples;
    for (const std::string& e : skippedExamples) examples += (examples.empty() ? "" : "; ") + e;
    return folder + ": " + std::to_string(skippedFiles) + " file(s) that are not DICOM or are damaged were skipped (" +
           examples + (int(skippedExamples.size()) < skippedFiles ? "; ..." : "") + ")";
}

FolderScan scanDicomFolder(const std::string& folder, const std::function<bool(double)>& progress) {
    quietDcmtk();
    std::error_code ec;
    if (!fs::exists(folder, ec)) throw InputError(folder + ": no such file or folder");
    if (!fs::is_directory(folder, ec)) throw InputError(folder + ": not a folder");

    std::vector<fs::path> files;
    for (auto it = fs::recursive_directory_iterator(folder, fs::directory_options::skip_permission_denied, ec);
         !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
        if (hidden(it->path())) {
            if (it->is_directory(ec)) it.disable_recursion_pending();
            continue;
        }
        if (it->is_regular_file(ec)) files.push_back(it->path());
        if (files.size() > 200000) throw InputError(folder + ": more than 200000 files; open the study's own folder");
    }
    if (ec) throw InputError(folder + ": cannot list the folder (" + ec.message() + ")");
    std::sort(files.begin(), files.end());

    FolderScan scan;
    std::map<std::string, std::size_t> byUid;
    std::map<std::string, std::vector<std::string>> damagedByUid;
    auto skip = [&](const fs::path& p, const std::string& why) {
        ++scan.skippedFiles;
        if (scan.skippedExamples.size() < 3) scan.skippedExamples.push_back(p.filename().string() + ": " + why);
    };
    for (std::size_t n = 0; n < files.size(); ++n) {
        if (progress && n % 16 == 0 && !progress(double(n) / double(files.size()))) throw Cancelled();
        const fs::path& p = files[n];
        DcmFileFormat ff;
        // Values over 1 KB stay on disk; DCMTK still checks every element against the file.
        const OFCondition c = loadDicomFile(ff, p.string(), 1024);
        DcmDataset* ds = ff.getDataset();
        if (c.bad()) {
            // A DICOM file damaged after its header still names its series: that series is then
            // refused when read. Anything else is skipped (not DICOM, or damaged beyond telling).
            const std::string uid = hasDicomMagic(p) ? text(ds, DCM_SeriesInstanceUID) : "";
            if (uid.empty()) {
                skip(p, hasDicomMagic(p) ? std::string("damaged DICOM file (") + c.text() + ")" : "not DICOM");
                continue;
            }
            damagedByUid[uid].push_back(p.string() + ": damaged DICOM file (" + c.text() + ")");
            continue;
        }
        OFString sop;
        ff.getMetaInfo()->findAndGetOFString(DCM_MediaStorageSOPClassUID, sop);
        if (sop == UID_MediaStorageDirectoryStorage) {
            ++scan.dicomdirs;
            continue;
        }
        // Anonymised exports may blank the Series Instance UID: such files form one series per folder.
        const std::string uid = text(ds, DCM_SeriesInstanceUID);
        ++scan.dicomFiles;
        auto [it, fresh] = byUid.emplace(uid.empty() ? "folder:" + p.parent_path().string() : uid, scan.series.size());
        if (fresh) {
            SeriesEntry e;
            e.uid = uid;
            e.modality = text(ds, DCM_Modality);
            e.description = text(ds, DCM_SeriesDescription);
            e.seriesNumber = text(ds, DCM_SeriesNumber);
            e.patientName = text(ds, DCM_PatientName);
            e.patientId = text(ds, DCM_PatientID);
            e.studyUid = text(ds, DCM_StudyInstanceUID);
            e.studyDate = text(ds, DCM_StudyDate);
            e.studyDescription = text(ds, DCM_StudyDescription);
            e.bodyPart = text(ds, DCM_BodyPartExamined);
            e.kernel = text(ds, DCM_ConvolutionKernel);
            Float64 thickness = 0;
            if (ds->findAndGetFloat64(DCM_SliceThickness, thickness).good() && thickness > 0) e.sliceThicknessMm = thickness;
            OFString sopClass;
            ds->findAndGetOFString(DCM_SOPClassUID, sopClass);
            e.segmentation = sopClass == UID_SegmentationStorage || sopClass == "1.2.840.10008.5.1.4.1.1.66.7";
            e.images = ds->tagExists(DCM_PixelData) && !e.segmentation;
            scan.series.push_back(e);
        }
        SeriesEntry& e = scan.series[it->second];
        e.paths.push_back(p.string());
        e.files = int(e.paths.size());
    }
    for (auto& [uid, list] : damagedByUid) {
        const auto it = byUid.find(uid);
        if (it == byUid.end()) {
            SeriesEntry e;
            e.uid = uid;
            e.damaged = list;
            scan.series.push_back(e);
        } else {
            scan.series[it->second].damaged = list;
        }
    }
    if (progress && !progress(1.0)) throw Cancelled();
    // Patient, then study (date, UID), then series number (numerically), then UID.
    std::stable_sort(scan.series.begin(), scan.series.end(), [](const SeriesEntry& a, const SeriesEntry& b) {
        const long na = std::strtol(a.seriesNumber.c_str(), nullptr, 10), nb = std::strtol(b.seriesNumber.c_str(), nullptr, 10);
        return std::tie(a.patientId, a.studyDate, a.studyUid, na, a.uid) <
               std::tie(b.patientId, b.studyDate, b.studyUid, nb, b.uid);
    });
    return scan;
}

}  // namespace cv::io
