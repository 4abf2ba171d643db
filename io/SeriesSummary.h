// What names a series wherever ClearView lists one: a folder scan (io/DicomScan.h), the study
// store (io/DicomVerify.h, io/net/StudyStore.h) and an archive's find (io/net/Archive.h). One set
// of names, one Series Number type, read, shown and ordered one way.
//
// The lists' own rows (SeriesEntry, net::SeriesInfo, net::StoredSeries) are each a summary with
// what their source adds (a scan's files, an archive's instance count, the store's folder), so
// they derive from it: every list reads the same fields (e.seriesUid, e.number) and
// sortBySeriesNumber() takes any of them. An InstanceHeader is an instance, not a series: it holds
// the summary of the series it belongs to as a member.
#pragma once

#include <algorithm>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace clearview::io {

struct SeriesSummary {
    std::string seriesUid;      // Series Instance UID (0020,000E); "" where the files have none
    std::string modality;       // Modality (0008,0060): "CT", "SEG", ...
    std::string description;    // Series Description (0008,103E)
    std::optional<int> number;  // Series Number (0020,0011), as parseSeriesNumber() reads it
};

// The Series Number a DICOM IS value gives (PS3.5 section 6.2: an optional + or - and digits,
// leading and trailing spaces allowed, from -2147483648 to 2147483647). nullopt where there is
// none: the text is empty or all spaces, or no such value ("1.5", "12a", "1\2", "99999999999").
std::optional<int> parseSeriesNumber(const std::string& text);

// The Series Number as the lists show it: its decimal digits ("-3", "201"), "" when there is none.
std::string seriesNumberText(const std::optional<int>& number);

// The key of the order by Series Number: numbered series by their number, then those without one
// (equal among themselves). Compare keys with <.
inline std::pair<bool, int> seriesNumberKey(const std::optional<int>& number) {
    return {!number.has_value(), number.value_or(0)};
}

// Sorts series (SeriesSummary or a row derived from it) by seriesNumberKey(), stably: among equal
// numbers, and among those without one, they keep the order they came in.
template <class Series>
void sortBySeriesNumber(std::vector<Series>& series) {
    std::stable_sort(series.begin(), series.end(),
                     [](const SeriesSummary& a, const SeriesSummary& b) {
                         return seriesNumberKey(a.number) < seriesNumberKey(b.number);
                     });
}

}  // namespace clearview::io
