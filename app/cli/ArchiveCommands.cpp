#include "app/cli/ArchiveCommands.h"

#include <iostream>

#include "app/common/Archive.h"

namespace cv::app {

bool runArchiveCommands(CliOptions& o) {
    if (o.help)
        return false;
    if (!o.archive.find.empty()) {
        std::cout << findStudiesJson(o.archive).dump(2) << "\n";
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
    std::cerr << "sent " << sendToArchive(o.archive, o.dicomSc) << "\n";
}

}  // namespace cv::app
