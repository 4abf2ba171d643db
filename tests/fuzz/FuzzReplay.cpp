// Replays inputs through one fuzz target's entry point (LLVMFuzzerTestOneInput) without libFuzzer:
// the regression run of every target's corpus (docs/TESTING.md, "Fuzzing"), built by the normal
// compiler into cv_fuzz_replay_NAME and run by CTest (label fuzz; under ASan and UBSan in the
// asan preset).
//   cv_fuzz_replay_NAME [--max-len=N] PATH... [--optional PATH...]
// A PATH is a file, or a folder whose regular files are all read (recursively, in name order).
// As libFuzzer loads a corpus, an input longer than N bytes is cut to its first N. Paths after
// --optional (the shared data's) may be absent: they are then named and passed over. A target
// that aborts or crashes ends the run; the input it was given is named on stdout just before.
// The empty input runs first, as libFuzzer starts. Exit 0 when every input ran, 1 when a
// required path is missing or a file cannot be read.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size);

namespace {

namespace fs = std::filesystem;

bool readFile(const fs::path& p, std::size_t maxLen, std::vector<uint8_t>& bytes) {
    std::ifstream in(p, std::ios::binary);
    if (!in)
        return false;
    bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    if (bytes.size() > maxLen)
        bytes.resize(maxLen);
    return !in.bad();
}

}  // namespace

int main(int argc, char** argv) {
    std::size_t maxLen = SIZE_MAX;
    bool optional = false;
    std::vector<fs::path> inputs;
    int absent = 0;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a.rfind("--max-len=", 0) == 0) {
            maxLen = std::strtoull(a.c_str() + 10, nullptr, 10);
            continue;
        }
        if (a == "--optional") {
            optional = true;
            continue;
        }
        std::error_code ec;
        if (fs::is_directory(a, ec)) {
            std::vector<fs::path> found;
            for (const auto& e : fs::recursive_directory_iterator(a, ec))
                if (e.is_regular_file())
                    found.push_back(e.path());
            std::sort(found.begin(), found.end());
            inputs.insert(inputs.end(), found.begin(), found.end());
        } else if (fs::is_regular_file(a, ec)) {
            inputs.emplace_back(a);
        } else if (optional) {
            std::printf("absent, passed over: %s\n", a.c_str());
            ++absent;
        } else {
            std::fprintf(stderr, "%s: no such file or folder\n", a.c_str());
            return 1;
        }
    }
    // The empty input first, as libFuzzer starts.
    const uint8_t none = 0;
    LLVMFuzzerTestOneInput(&none, 0);
    std::vector<uint8_t> bytes;
    for (const fs::path& p : inputs) {
        if (!readFile(p, maxLen, bytes)) {
            std::fprintf(stderr, "%s: cannot be read\n", p.c_str());
            return 1;
        }
        std::printf("%s (%zu bytes)\n", p.c_str(), bytes.size());
        std::fflush(stdout);
        LLVMFuzzerTestOneInput(bytes.data(), bytes.size());
    }
    std::printf("replayed %zu inputs%s\n", inputs.size(),
                absent ? " (some optional paths absent: the shared data?)" : "");
    return 0;
}
