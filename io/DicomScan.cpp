#include "io/DicomScan.h"

#include <dcmtk/config/osconfig.h>
#include <dcmtk/dcmdata/dctk.h>

#include <dirent.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <climits>
#include <cstring>
#include <filesystem>
#include <map>
#include <tuple>

#include "core/Error.h"
#include "io/DicomFile.h"
#include "io/DicomProbe.h"
#include "io/DicomText.h"
#include "io/LibraryLogs.h"

namespace clearview::io {

namespace fs = std::filesystem;

namespace {

bool hidden(const fs::path& p) {
    const std::string name = p.filename().string();
    return !name.empty() && name[0] == '.';
}

// ---- subfolders too deep to open by path ----

// A folder however long its path: `base` (a folder the system opens) by path, the rest of `path`
// below it a component at a time relative to the one before, never through a symbolic link (the
// scan follows none either). -1 when it cannot be opened.
int openBelow(const fs::path& base, const fs::path& path) {
    int fd = ::open(base.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    for (const fs::path& part : path.lexically_relative(base)) {
        if (fd < 0)
            return -1;
        if (part.empty() || part == ".")
            continue;
        const int next =
            ::openat(fd, part.c_str(), O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
        ::close(fd);
        fd = next;
    }
    return fd;
}

// Whether the regular file `name` in folder `dir` starts as DICOM does: "DICM" after the 128-byte
// preamble. Never opens anything but a regular file, never blocks.
bool startsAsDicom(int dir, const char* name) {
    const int fd = ::openat(dir, name, O_RDONLY | O_NONBLOCK | O_NOFOLLOW | O_CLOEXEC);
    if (fd < 0)
        return false;
    struct stat st {};
    char head[132];
    const bool dicom = ::fstat(fd, &st) == 0 && S_ISREG(st.st_mode) &&
                       ::pread(fd, head, sizeof head, 0) == ssize_t(sizeof head) &&
                       std::memcmp(head + 128, "DICM", 4) == 0;
    ::close(fd);
    return dicom;
}

// Counts the DICOM files under folder `dir` (at `where`, `level` levels below the scanned folder)
// into `out`, visiting at most `budget` entries and 512 levels further down.
void lookInto(int dir, const std::string& where, int level, int levelsLeft, TooDeep& out,
              long& budget) {
    DIR* d = ::fdopendir(::dup(dir));
    if (!d)
        return;
    std::vector<std::string> folders;
    int dicom = 0;
    while (dirent* e = ::readdir(d)) {
        if (--budget < 0)
            break;
        const std::string name = e->d_name;
        if (name.empty() || name[0] == '.')  // ".", "..", hidden, as the scan skips them
            continue;
        unsigned char type = e->d_type;
        if (type == DT_UNKNOWN) {
            struct stat st {};
            if (::fstatat(dir, name.c_str(), &st, AT_SYMLINK_NOFOLLOW) != 0)
                continue;
            type = S_ISDIR(st.st_mode) ? DT_DIR : S_ISREG(st.st_mode) ? DT_REG : DT_UNKNOWN;
        }
        if (type == DT_DIR)
            folders.push_back(name);
        else if (type == DT_REG && startsAsDicom(dir, name.c_str()))
            ++dicom;
    }
    ::closedir(d);
    if (dicom > 0) {
        out.dicomFiles += dicom;
        if (out.firstDicomFolder.empty()) {
            out.firstDicomFolder = where;
            out.firstDicomDepth = level;
        }
    }
    if (levelsLeft <= 0)
        return;
    for (const std::string& name : folders) {
        if (budget < 0)
            return;
        const int sub =
            ::openat(dir, name.c_str(), O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
        if (sub < 0)
            continue;
        lookInto(sub, where + "/" + name, level + 1, levelsLeft - 1, out, budget);
        ::close(sub);
    }
}

}  // namespace

std::string FolderScan::notice(const std::string& folder) const {
    std::string deep;
    if (tooDeep.folders > 0) {
        const std::string searched = "the search went " + std::to_string(tooDeep.depth) +
                                     " levels down, to paths of " + std::to_string(PATH_MAX - 1) +
                                     " characters, the longest this system opens";
        deep = tooDeep.dicomFiles > 0
                   ? std::to_string(tooDeep.dicomFiles) +
                         " DICOM file(s) lie in subfolders too deep to be read (" + searched +
                         "); some lie " + std::to_string(tooDeep.firstDicomDepth) +
                         " levels down, in " + tooDeep.firstDicomFolder +
                         ". Move that folder to a shorter path and open it there"
                   : std::to_string(tooDeep.folders) + " subfolder(s) lie too deep to be read (" +
                         searched + "); no DICOM file was found in them";
    }
    const int others = skippedFiles - tooDeep.folders;
    std::string rest;
    if (others > 0) {
        std::string examples;
        for (const std::string& e : skippedExamples)
            examples += (examples.empty() ? "" : "; ") + e;
        rest = std::to_string(others) +
               (unreadableFiles > tooDeep.folders
                    ? " file(s) that are not DICOM, are damaged or cannot be read were skipped ("
                    : " file(s) that are not DICOM or are damaged were skipped (") +
               examples + (int(skippedExamples.size()) < others ? "; ..." : "") + ")";
    }
    if (deep.empty() && rest.empty())
        return {};
    return folder + ": " + deep + (!deep.empty() && !rest.empty() ? "; besides, " : "") + rest;
}

FolderScan scanDicomFolder(const std::string& folder, const Progress& progress) {
    quietDcmtk();
    std::error_code ec;
    const fs::file_status status = fs::status(folder, ec);
    if (ec && ec != std::errc::no_such_file_or_directory)
        throw InputError(folder + ": " + openFailure(folder, ec.value()));
    if (!fs::exists(status))
        throw InputError(folder + ": no such file or folder");
    if (!fs::is_directory(status))
        throw InputError(folder + ": not a folder");

    FolderScan scan;
    std::vector<fs::path> files, tooLong;
    for (auto it = fs::recursive_directory_iterator(
             folder, fs::directory_options::skip_permission_denied, ec);
         !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
        if (hidden(it->path())) {
            if (it->is_directory(ec))
                it.disable_recursion_pending();
            continue;
        }
        // A folder whose path the system cannot open: its files cannot be read, and the listing
        // must not fail on it.
        if (it->path().native().size() >= PATH_MAX - 1) {
            std::error_code typeError;
            if (it->is_directory(typeError)) {
                it.disable_recursion_pending();
                tooLong.push_back(it->path());
                scan.tooDeep.depth = std::max(scan.tooDeep.depth, it.depth());
                continue;
            }
        }
        // Regular files, and what is neither a file nor a folder (FIFOs, devices, sockets) so that
        // the notice can say it was left alone; the probe never opens those.
        std::error_code typeError;
        if (!it->is_directory(typeError))
            files.push_back(it->path());
        if (files.size() > 200000)
            throw InputError(folder + ": more than 200000 files; open the study's own folder");
    }
    if (ec)
        throw InputError(folder + ": cannot list the folder (" + openFailure(folder, ec.value()) +
                         ")");
    std::sort(files.begin(), files.end());

    // Series by (series UID, study UID, frame of reference): one UID that two studies share stays
    // two series.
    std::map<std::tuple<std::string, std::string, std::string>, std::size_t> byKey;
    std::map<std::string, std::vector<std::string>> damagedByUid;
    std::vector<std::map<std::string, std::string>>
        instances;  // per series: SOP Instance UID -> its place and size
    std::vector<int> copies;
    auto skip = [&](const fs::path& p, const std::string& why, bool unreadable = false) {
        ++scan.skippedFiles;
        scan.unreadableFiles += unreadable ? 1 : 0;
        // Files that could not be read come first among the examples: they may be slices.
        const std::string example = p.filename().string() + ": " + why;
        // (Subfolders too deep to open are counted as unreadable, but said apart: notice().)
        if (unreadable)
            scan.skippedExamples.insert(
                scan.skippedExamples.begin() +
                    std::min<std::ptrdiff_t>(
                        {std::ptrdiff_t(scan.unreadableFiles - scan.tooDeep.folders - 1), 3,
                         std::ptrdiff_t(scan.skippedExamples.size())}),
                example);
        else
            scan.skippedExamples.push_back(example);
        if (scan.skippedExamples.size() > 3)
            scan.skippedExamples.resize(3);
    };
    // Counted as skipped (unreadable), and said where DICOM files lie there: notice().
    long budget = 200000;
    for (const fs::path& p : tooLong) {
        ++scan.skippedFiles;
        ++scan.unreadableFiles;
        ++scan.tooDeep.folders;
        if (const int fd = openBelow(folder, p); fd >= 0) {
            const fs::path below = p.lexically_relative(folder);
            lookInto(fd, p.string(), int(std::distance(below.begin(), below.end())), 512,
                     scan.tooDeep, budget);
            ::close(fd);
        }
    }
    for (std::size_t n = 0; n < files.size(); ++n) {
        if (progress && n % 16 == 0 && !progress(double(n) / double(files.size())))
            throw Cancelled();
        const fs::path& p = files[n];
        const DicomProbe probe = probeDicomFile(p.string());
        if (probe.kind == DicomProbe::Kind::NotRegular ||
            probe.kind == DicomProbe::Kind::Unreadable) {
            skip(p, probe.reason, true);
            continue;
        }
        if (probe.kind == DicomProbe::Kind::NotDicom) {
            skip(p, probe.reason);
            continue;
        }
        if (probe.kind == DicomProbe::Kind::Damaged) {
            // A DICOM file damaged after its header still names its series: that series is then
            // refused when read. Anything else is skipped (damaged beyond telling).
            if (probe.seriesUid.empty())
                skip(p, "damaged DICOM file (" + probe.reason + ")");
            else
                damagedByUid[probe.seriesUid].push_back(p.string() + ": damaged DICOM file (" +
                                                        probe.reason + ")");
            continue;
        }
        DcmFileFormat ff;
        // Values over 1 KB stay on disk; DCMTK still checks every element against the file.
        const OFCondition c = loadProbedDicomFile(ff, p.string(), 1024);
        DcmDataset* ds = ff.getDataset();
        if (c.bad()) {
            const std::string uid = dicomString(ds, DCM_SeriesInstanceUID);
            if (uid.empty())
                skip(p, std::string("damaged DICOM file (") + c.text() + ")");
            else
                damagedByUid[uid].push_back(p.string() + ": damaged DICOM file (" + c.text() + ")");
            continue;
        }
        OFString sop;
        ff.getMetaInfo()->findAndGetOFString(DCM_MediaStorageSOPClassUID, sop);
        if (sop == UID_MediaStorageDirectoryStorage) {
            ++scan.dicomdirs;
            continue;
        }
        // Anonymised exports may blank the Series Instance UID: such files form one series per
        // folder.
        const std::string uid = dicomString(ds, DCM_SeriesInstanceUID);
        const std::string study = dicomString(ds, DCM_StudyInstanceUID),
                          frame = dicomString(ds, DCM_FrameOfReferenceUID);
        ++scan.dicomFiles;
        auto [it, fresh] = byKey.emplace(
            std::tuple{uid.empty() ? "folder:" + p.parent_path().string() : uid, study, frame},
            scan.series.size());
        if (fresh) {
            SeriesEntry e;
            e.seriesUid = uid;
            e.modality = dicomString(ds, DCM_Modality);
            e.description = dicomString(ds, DCM_SeriesDescription);
            e.number = parseSeriesNumber(dicomString(ds, DCM_SeriesNumber));
            e.patientName = dicomString(ds, DCM_PatientName);
            e.patientId = dicomString(ds, DCM_PatientID);
            e.studyUid = study;
            e.frameOfReferenceUid = frame;
            e.studyDate = dicomString(ds, DCM_StudyDate);
            e.studyDescription = dicomString(ds, DCM_StudyDescription);
            e.bodyPart = dicomString(ds, DCM_BodyPartExamined);
            e.kernel = dicomString(ds, DCM_ConvolutionKernel);
            Float64 thickness = 0;
            if (ds->findAndGetFloat64(DCM_SliceThickness, thickness).good() && thickness > 0)
                e.sliceThicknessMm = thickness;
            OFString sopClass;
            ds->findAndGetOFString(DCM_SOPClassUID, sopClass);
            e.segmentation =
                sopClass == UID_SegmentationStorage || sopClass == "1.2.840.10008.5.1.4.1.1.66.7";
            e.images = ds->tagExists(DCM_PixelData) && !e.segmentation;
            scan.series.push_back(e);
            instances.emplace_back();
            copies.push_back(0);
        }
        // The same instance twice (a folder copied into itself, an export beside its source): read
        // once. Anonymisers that give every file one SOP Instance UID are told apart by position.
        const std::string instance = dicomString(ds, DCM_SOPInstanceUID);
        const std::string where =
            dicomString(ds, DCM_ImagePositionPatient) + "|" + dicomString(ds, DCM_InstanceNumber);
        if (!instance.empty()) {
            auto [known, added] = instances[it->second].emplace(instance, where);
            if (!added && known->second == where) {
                ++copies[it->second];
                continue;
            }
        }
        SeriesEntry& e = scan.series[it->second];
        e.paths.push_back(p.string());
        e.files = int(e.paths.size());
    }
    for (std::size_t i = 0; i < scan.series.size(); ++i)
        if (copies[i] > 0)
            scan.series[i].notices.push_back(
                std::to_string(copies[i]) +
                " file(s) are copies of other slices of this "
                "series (the same SOP Instance UID) and were read once");
    // A series UID that several studies or frames of reference share: kept apart, and said so.
    std::map<std::string, std::vector<std::size_t>> byUid;
    for (std::size_t i = 0; i < scan.series.size(); ++i)
        if (!scan.series[i].seriesUid.empty())
            byUid[scan.series[i].seriesUid].push_back(i);
    for (const auto& [uid, members] : byUid) {
        if (members.size() < 2)
            continue;
        bool studies = false;
        for (std::size_t i : members)
            studies = studies || scan.series[i].studyUid != scan.series[members[0]].studyUid;
        for (std::size_t i : members) {
            SeriesEntry& e = scan.series[i];
            e.sharedUid = int(members.size());
            e.notices.push_back(
                "its Series Instance UID " + uid + " is shared by " +
                std::to_string(members.size()) + " sets of files with different " +
                (studies ? "Study Instance UIDs" : "Frames of Reference") +
                " (a faulty anonymiser or export?): they are kept apart as separate series, never "
                "merged; this one has " +
                std::to_string(e.files) + " file(s), " +
                (studies ? "study " + (e.studyUid.empty() ? std::string("(none)") : e.studyUid)
                         : "frame of reference " + (e.frameOfReferenceUid.empty()
                                                        ? std::string("(none)")
                                                        : e.frameOfReferenceUid)));
        }
    }
    for (auto& [uid, list] : damagedByUid) {
        bool found = false;
        for (SeriesEntry& e : scan.series)
            if (e.seriesUid == uid) {
                e.damaged.insert(e.damaged.end(), list.begin(), list.end());
                found = true;
            }
        if (!found) {
            SeriesEntry e;
            e.seriesUid = uid;
            e.damaged = list;
            scan.series.push_back(e);
        }
    }
    if (progress && !progress(1.0))
        throw Cancelled();
    // Patient, then study (date, UID), then Series Number (the archives' order: numbered ones by
    // their number, those without one last), then UID.
    std::stable_sort(scan.series.begin(), scan.series.end(),
                     [](const SeriesEntry& a, const SeriesEntry& b) {
                         const auto na = seriesNumberKey(a.number), nb = seriesNumberKey(b.number);
                         return std::tie(a.patientId, a.studyDate, a.studyUid, na, a.seriesUid) <
                                std::tie(b.patientId, b.studyDate, b.studyUid, nb, b.seriesUid);
                     });
    return scan;
}

}  // namespace clearview::io
