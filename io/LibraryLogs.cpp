#include "io/LibraryLogs.h"

#include <dcmtk/config/osconfig.h>
#include <dcmtk/oflog/oflog.h>

namespace clearview::io {

void quietDcmtk() {
    static const bool once = [] {
        OFLog::configure(OFLogger::FATAL_LOG_LEVEL);
        return true;
    }();
    (void)once;
}

}  // namespace clearview::io
