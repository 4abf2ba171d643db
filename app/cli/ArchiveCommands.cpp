#include "app/cli/ArchiveCommands.h"

#include <iostream>

#include "app/common/Archive.h"
#include "core/Error.h"
#include "io/net/StudyStore.h"

namespace clearview::app {

namespace {

using json = nlohmann::ordered_json;

json problemsJson(const std::vector<io::net::StoreProblem>& problems) {
    json list = json::array();
    auto uid = [](const std::string& u) { return u.empty() ? json(nullptr) : json(u); };
    for (const io::net::StoreProblem& p : problems)
        list.push_back({{"path", p.path},
                        {"study_uid", uid(p.studyUid)},
                        {"series_uid", uid(p.seriesUid)},
                        {"sop_uid", uid(p.sopUid)},
                        {"problem", p.problem}});
    return list;
}

json countsJson(const std::string& root, const io::net::StoreCounts& c) {
    return {{"store", root},
            {"patients", c.patients},
            {"studies", c.studies},
            {"series", c.series},
            {"files", c.files}};
}

// --store-check: the report on stdout; exit 3 (InputError) when it lists a problem.
void checkStore(const std::string& root) {
    const io::net::StoreCheck c = io::net::StudyStore::check(root);
    json report = countsJson(c.root, c.counts);
    report["index"] = c.index;
    report["verified"] = c.verified;
    report["problems"] = problemsJson(c.problems);
    std::cout << report.dump(2) << "\n";
    if (c.ok())
        return;
    if (c.index != "ok")  // the first problem says how to remake it
        throw InputError("the study store " + c.root + ": " + c.problems.front().problem);
    throw InputError("the study store " + c.root + ": " + std::to_string(c.problems.size()) +
                     " problem(s), the first " + c.problems.front().path + ": " +
                     c.problems.front().problem + " (all of them on stdout)");
}

void rebuildStore(const std::string& root) {
    const io::net::StoreRebuild r = io::net::StudyStore::rebuild(root);
    json report = countsJson(r.root, r.counts);
    report["removed"] = problemsJson(r.left);
    std::cout << report.dump(2) << "\n";
    std::cerr << "rebuilt the index of the study store " << r.root << ": " << r.counts.studies
              << " studies, " << r.counts.series << " series, " << r.counts.files << " files"
              << (r.left.empty() ? std::string()
                                 : "; " + std::to_string(r.left.size()) +
                                       " could not be indexed and were removed (listed on stdout)")
              << "\n";
}

}  // namespace

bool runArchiveCommands(CliOptions& o) {
    if (o.help)
        return false;
    if (o.storeCheck || o.storeRebuild) {
        (o.storeCheck ? checkStore : rebuildStore)(o.archive.storeRoot());
        return true;
    }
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
    if (!o.archive.send)
        return;
    for (const std::string& file : {o.dicomSc, o.exportSeg})
        if (!file.empty()) {
            const std::string uid = sendToArchive(o.archive, file);  // "sent" only once it is
            std::cerr << "sent " << uid << "\n";
        }
}

}  // namespace clearview::app
