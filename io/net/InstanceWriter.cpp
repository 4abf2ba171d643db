#include "io/net/InstanceWriter.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>

// clang-format off
#include <dcmtk/config/osconfig.h>  // first of DCMTK's headers
// clang-format on
#include <dcmtk/dcmdata/dcdeftag.h>
#include <dcmtk/dcmdata/dcfilefo.h>

#include "core/Error.h"
#include "io/DicomText.h"
#include "io/DicomVerify.h"
#include "io/LibraryLogs.h"
#include "io/net/HttpRequest.h"

namespace clearview::io::net {

namespace fs = std::filesystem;

void InstanceWriter::begin(const PartHeaders& headers) {
    if (expected_ > 0 && int(files_.size()) >= expected_)
        throw InputError(prefix_ + "sent more instances than the " + std::to_string(expected_) +
                         " its series search announced");
    if (const auto it = headers.find("content-type"); it != headers.end()) {
        const std::string type = contentTypeParameter(it->second, "");
        if (type != "application/dicom")
            throw InputError(prefix_ + "sent a part (" + part() + ") of type \"" +
                             remoteText(type, 80) + "\", not application/dicom");
    }
    path_ = (fs::path(folder_) / ("w" + std::to_string(files_.size() + 1) + ".dcm")).string();
    fd_ = ::open(path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd_ < 0)
        cannotWrite();
    bytes_ = 0;
}

void InstanceWriter::data(const char* bytes, std::size_t n) {
    bytes_ += n;
    if (bytes_ > maxBytes_)
        throw InputError(prefix_ + "sent an instance (" + part() + ") larger than " +
                         megabytes(maxBytes_) + " (--max-instance-mb " +
                         std::to_string(maxBytes_ >> 20) + ")");
    while (n > 0) {
        const ssize_t w = ::write(fd_, bytes, n);
        if (w < 0 && errno == EINTR)
            continue;
        if (w <= 0)
            cannotWrite();
        bytes += w;
        n -= std::size_t(w);
    }
}

void InstanceWriter::end() {
    if (::fsync(fd_) != 0)
        cannotWrite();
    ::close(fd_);
    fd_ = -1;
    quietDcmtk();
    DcmFileFormat ff;
    if (ff.loadFileUntilTag(path_.c_str(), EXS_Unknown, EGL_noChange, DCM_MaxReadLength,
                            ERM_autoDetect, DCM_PixelData)
            .bad())
        throw InputError(prefix_ + "sent a part (" + part() + ") that is not DICOM");
    DcmDataset* ds = ff.getDataset();
    const std::string sop = dicomString(ds, DCM_SOPInstanceUID);
    const std::string series = dicomString(ds, DCM_SeriesInstanceUID);
    if (dicomString(ds, DCM_StudyInstanceUID) != studyUid_ ||
        (!seriesUid_.empty() && series != seriesUid_))
        throw InputError(prefix_ + "sent an instance (" + part() +
                         ") of another study or series than the one asked for");
    if (!isDicomUid(sop) || !isDicomUid(series))
        throw InputError(prefix_ + "sent an instance (" + part() +
                         ") whose SOP Instance or Series Instance UID is no UID");
    files_.push_back(path_);
    if (progress_ && !progress_(int(files_.size()), expected_))
        throw Cancelled();
}

std::string InstanceWriter::part() const {
    return "part " + std::to_string(files_.size() + 1) + " of " +
           (seriesUid_.empty() ? "study " + studyUid_ : "series " + seriesUid_);
}

void InstanceWriter::cannotWrite() const {
    throw OutputError("the study store cannot take " + part() + " from the archive " + service_ +
                      " (" + std::strerror(errno) + ")");
}

InstanceWriter::~InstanceWriter() {
    if (fd_ >= 0)
        ::close(fd_);
}

}  // namespace clearview::io::net
