// The DICOM fuzzers hand their bytes to our readers through a file, as a user's data arrives:
// DCMTK's file reader keeps large values on disk until asked for and checks them against the file,
// which its memory-buffer reader cannot do. One file per process in /dev/shm (else /tmp).
#pragma once

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <string>

#include <dcmtk/config/osconfig.h>
#include <dcmtk/oflog/oflog.h>

namespace clearview::fuzz {

inline std::string writeInput(const uint8_t* data, std::size_t size, const char* suffix) {
    static const std::string path = [suffix] {
        OFLog::configure(OFLogger::FATAL_LOG_LEVEL);
        const char* dir = access("/dev/shm", W_OK) == 0 ? "/dev/shm" : "/tmp";
        return std::string(dir) + "/clearview-fuzz-" + std::to_string(getpid()) + suffix;
    }();
    if (FILE* f = std::fopen(path.c_str(), "wb")) {
        if (size)
            std::fwrite(data, 1, size, f);
        std::fclose(f);
    }
    return path;
}

}  // namespace clearview::fuzz
