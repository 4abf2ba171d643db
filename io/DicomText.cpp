#include "io/DicomText.h"

namespace clearview::io {

std::string dicomString(DcmItem* item, const DcmTagKey& tag) {
    OFString v;
    if (!item || item->findAndGetOFStringArray(tag, v).bad())
        return {};
    std::string s(v.c_str(), v.length());
    while (!s.empty() && (s.back() == ' ' || s.back() == '\0'))
        s.pop_back();
    return s;
}

}  // namespace clearview::io
