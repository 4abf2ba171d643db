#include "io/net/Archive.h"

#include <algorithm>

#include "io/data/Error.h"

namespace cv::io::net {

namespace {

bool allDigits(const std::string& s) {
    return !s.empty() &&
           std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
}

}  // namespace

const std::vector<std::string>& findKeyNames() {
    static const std::vector<std::string> names = {"PatientID",         "PatientName",
                                                   "StudyDate",         "AccessionNumber",
                                                   "ModalitiesInStudy", "StudyInstanceUID"};
    return names;
}

void checkFindKey(const std::string& key, const std::string& value) {
    const auto& keys = findKeyNames();
    if (std::find(keys.begin(), keys.end(), key) == keys.end()) {
        std::string names;
        for (const std::string& k : keys)
            names += (names.empty() ? "" : ", ") + k;
        throw UsageError("--find: unknown key \"" + key + "\" (the keys: " + names + ")");
    }
    if (value.empty() || value.size() > 64 || value.find('\\') != std::string::npos)
        throw UsageError("--find " + key + "=: a value of 1 to 64 characters without backslash");
    if (key == "StudyDate") {
        const auto dash = value.find('-');
        const bool ok = dash == std::string::npos
                            ? value.size() == 8 && allDigits(value)
                            : dash == 8 && value.size() == 17 && allDigits(value.substr(0, 8)) &&
                                  allDigits(value.substr(9));
        if (!ok)
            throw UsageError("--find StudyDate=" + value +
                             ": expected YYYYMMDD or YYYYMMDD-YYYYMMDD");
    }
}

}  // namespace cv::io::net
