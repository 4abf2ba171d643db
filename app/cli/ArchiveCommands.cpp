#include "app/cli/ArchiveCommands.h"

#include <iostream>

#include "app/common/Archive.h"

namespace cv::app {

bool runArchiveCommands(CliOptions& o) {
    if (o.help)
        return false;
    if (!o.archive.find.empty()) {
        const nlohmann::ordered_json found = findStudiesJson(o.archive);
        // Text the archive sent that is not UTF-8 cannot stop the listing (the archive's values
        // are cleaned, io/net/Archive.h; this is the last guard).
        std::cout << found.dump(2, ' ', false, nlohmann::ordered_json::error_handler_t::replace)
                  << "\n";
        for (const auto& s : found["studies"])
            if (s.contains("series_error"))
                std::cerr << "notice: study " << s["study_uid"].get<std::string>()
                          << ": its series are not listed: " << s["series_error"].get<std::string>()
                          << "\n";
        if (found["more"].get<bool>())
            std::cerr << "notice: more studies match than the " << o.archive.limit
                      << " listed (--limit N lists more; more keys narrow the search)\n";
        return true;
    }
    if (o.archive.study.empty())
        return false;
    const StoredStudy stored = retrieveIntoStore(o.archive, o.study.series, std::cerr);
    o.study.dicomFolder = stored.folder;
    if (!stored.series.empty())
        o.study.series = stored.series;  // a Series Number of --study, as its UID
    return o.archiveOnly;
}

void sendArchiveCapture(const CliOptions& o) {
    if (!o.archive.send || o.dicomSc.empty())
        return;
    const std::string uid = sendToArchive(o.archive, o.dicomSc);  // "sent" only once it is
    std::cerr << "sent " << uid << "\n";
}

}  // namespace cv::app
