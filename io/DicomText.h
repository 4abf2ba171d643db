// The one way io reads a DICOM attribute as text (DCMTK).
#pragma once

#include <string>

// clang-format off
#include <dcmtk/config/osconfig.h>  // first of DCMTK's headers
// clang-format on
#include <dcmtk/dcmdata/dcitem.h>

namespace clearview::io {

// The value of `tag` in `item` as text, its values joined by '\', without DICOM's trailing
// padding (a space, or a NUL after a UID); "" where the item or the attribute is absent.
std::string dicomString(DcmItem* item, const DcmTagKey& tag);

}  // namespace clearview::io
