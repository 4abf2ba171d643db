#include "app/common/Archive.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <ostream>

#include "core/Error.h"
#include "io/SeriesSummary.h"
#include "io/net/DicomArchive.h"
#include "io/net/DicomWebArchive.h"
#include "io/net/StudyStore.h"

namespace clearview::app {

namespace {

using json = nlohmann::ordered_json;

bool isNumber(const std::string& s) {
    return !s.empty() && s.size() < 10 &&
           std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
}

std::string seconds(double s) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.2f", s);
    return buf;
}

}  // namespace

std::string ArchiveOptions::storeRoot() const {
    return store.empty() ? io::net::StudyStore::defaultRoot() : store;
}

std::unique_ptr<io::net::Archive> openArchive(const ArchiveOptions& o) {
    if (!o.pacs.empty() && !o.dicomweb.empty())
        throw UsageError("give --pacs or --dicomweb, not both");
    if (!o.pacs.empty())
        return std::make_unique<io::net::DicomArchive>(io::net::parseDicomNode(o.pacs),
                                                       o.association);
    if (!o.dicomweb.empty())
        return std::make_unique<io::net::DicomWebArchive>(o.dicomweb, o.association);
    throw UsageError("no archive: give --pacs AET@HOST:PORT or --dicomweb URL");
}

json findStudiesJson(const ArchiveOptions& options) {
    return studiesJson(openArchive(options)->findStudies(options.find, options.limit),
                       options.limit);
}

json studiesJson(const io::net::FindResult& found, int limit) {
    json list = json::array();
    for (const io::net::StudyInfo& s : found.studies) {
        json series = json::array();
        for (const io::net::SeriesInfo& x : s.series)
            series.push_back({{"series_uid", x.seriesUid},
                              {"number", x.number ? json(*x.number) : json(nullptr)},
                              {"modality", x.modality},
                              {"description", x.description},
                              {"instances", x.instances}});
        json study = {{"study_uid", s.studyUid},       {"patient_id", s.patientId},
                      {"patient_name", s.patientName}, {"study_date", s.studyDate},
                      {"accession", s.accession},      {"description", s.description},
                      {"modalities", s.modalities},    {"series", series}};
        if (!s.seriesProblem.empty())
            study["series_error"] = s.seriesProblem;
        list.push_back(std::move(study));
    }
    return {{"studies", list}, {"limit", limit}, {"more", found.more}};
}

StoredStudy retrieveIntoStore(const ArchiveOptions& options, const std::string& series,
                              std::ostream& log, const io::net::InstanceProgress& progress) {
    const std::string& study = options.study;
    if (!io::net::isDicomUid(study))
        throw UsageError("--study: \"" + io::net::remoteText(study, 80) +
                         "\" is not a Study Instance UID (digits in components of one dot "
                         "apart, at most 64 characters)");
    if (!series.empty() && !isNumber(series) && !io::net::isDicomUid(series))
        throw UsageError("--series: \"" + io::net::remoteText(series, 80) +
                         "\" is neither a Series Number nor a Series Instance UID");
    io::net::StudyStore store(options.storeRoot());
    const std::string held = "the store " + store.root() + " holds ";
    // A Series Number: its UID from the store's index, else from the archive.
    std::string seriesUid = series;
    // (isNumber: at most 9 digits, an IS parseSeriesNumber always reads.)
    const bool byNumber = isNumber(series);
    const int number = byNumber ? io::parseSeriesNumber(series).value_or(0) : 0;
    if (byNumber)
        seriesUid = store.seriesWithNumber(study, number).value_or("");
    if (const auto folder = store.find(study)) {
        if (!series.empty() && seriesUid.empty())
            throw InputError("study " + study + " in the store " + store.root() +
                             " has no series " + series);
        log << held << "study " << study << ": nothing fetched\n";
        return {*folder, seriesUid};
    }
    const std::unique_ptr<io::net::Archive> archive = openArchive(options);
    if (byNumber && seriesUid.empty()) {
        std::string numbers;
        for (const io::net::SeriesInfo& s : archive->findSeries(study)) {
            if (s.number == number)
                seriesUid = s.seriesUid;
            if (s.number)
                numbers += (numbers.empty() ? "" : ", ") + io::seriesNumberText(s.number);
        }
        if (seriesUid.empty())
            throw InputError("the archive " + archive->label() + " has no series " + series +
                             " in study " + study +
                             (numbers.empty() ? "" : " (its series: " + numbers + ")"));
    }
    if (const auto folder = seriesUid.empty() ? std::nullopt : store.find(study, seriesUid)) {
        log << held << "series " << seriesUid << " of study " << study << ": nothing fetched\n";
        return {std::filesystem::path(*folder).parent_path().string(), seriesUid};
    }
    const std::string staging = store.beginImport();
    try {
        const io::net::Retrieved r = archive->retrieve(study, seriesUid, staging, progress);
        // What was stored, not what arrived: an instance sent twice is stored once.
        const io::net::CommittedImport stored =
            store.commitImport(staging, study, seriesUid, "the archive " + archive->label());
        log << "retrieved " << stored.instances << " instances of "
            << (seriesUid.empty() ? "study " + study : "series " + seriesUid) << " from "
            << archive->label() << " over " << r.method << " in " << seconds(r.seconds)
            << " s into the store " << store.root() << "\n";
        return {stored.folder, seriesUid};
    } catch (...) {
        store.abandonImport(staging);
        throw;
    }
}

std::string sendToArchive(const ArchiveOptions& options, const std::string& file) {
    return openArchive(options)->store(file);
}

}  // namespace clearview::app
