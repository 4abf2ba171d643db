// How long work reports how far it has come: called with the fraction done (0..1); returning
// false cancels (the work throws clearview::Cancelled, core/Error.h). Counting work names its own
// units instead (io/net/Archive.h, InstanceProgress: instances on disk of those expected).
#pragma once

#include <functional>

namespace clearview {

using Progress = std::function<bool(double fraction)>;

}  // namespace clearview
