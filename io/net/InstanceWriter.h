// Storage of what a WADO-RS retrieve sends (io/net/DicomWebArchive.cpp): each instance of a
// multipart answer into a file of its own in the study store's staging folder, checked as DICOM
// of the study (and series) asked for.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "io/net/Archive.h"
#include "io/net/Multipart.h"

namespace clearview::io::net {

// The study's (or series') instances from a WADO-RS answer into files of their own, each at
// most `maxBytes`, no more of them than the `expected` the search announced (when it did).
// Messages name the archive, the UID asked for and the part, never the staging file.
class InstanceWriter {
  public:
    InstanceWriter(std::string folder, std::string studyUid, std::string seriesUid,
                   std::string service, const InstanceProgress& progress, int expected,
                   std::uint64_t maxBytes)
        : folder_(std::move(folder)),
          studyUid_(std::move(studyUid)),
          seriesUid_(std::move(seriesUid)),
          service_(std::move(service)),
          prefix_("the archive " + service_ + " "),
          progress_(progress),
          expected_(expected),
          maxBytes_(maxBytes) {}
    ~InstanceWriter();
    InstanceWriter(const InstanceWriter&) = delete;
    InstanceWriter& operator=(const InstanceWriter&) = delete;

    void begin(const PartHeaders& headers);
    void data(const char* bytes, std::size_t n);
    void end();
    const std::vector<std::string>& files() const { return files_; }

  private:
    std::string part() const;
    [[noreturn]] void cannotWrite() const;

    std::string folder_, studyUid_, seriesUid_, service_, prefix_;
    const InstanceProgress& progress_;
    int expected_;
    std::uint64_t maxBytes_, bytes_ = 0;
    std::vector<std::string> files_;
    std::string path_;
    int fd_ = -1;
};

}  // namespace clearview::io::net
