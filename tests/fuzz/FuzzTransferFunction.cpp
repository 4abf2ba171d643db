// libFuzzer target: transfer function files (app/common/TransferFunctions.h). Any input must give a
// transfer function whose table holds numbers from 0 to 1, or throw clearview::InputError.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "app/common/Resources.h"
#include "app/common/TransferFunctions.h"
#include "core/Error.h"

#ifdef CLEARVIEW_FUZZ_STANDALONE
// The libFuzzer build compiles the parser without the app's embedded files (tests/fuzz/
// CMakeLists.txt); the replay links the real ones.
namespace clearview::embedded {
const Table& appResources() {
    static const Table none{nullptr, 0};
    return none;
}
}  // namespace clearview::embedded
#endif

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
    try {
        const clearview::render::TransferFunction tf = clearview::app::parseTransferFunction(
            std::string(reinterpret_cast<const char*>(data), size), "fuzz.json");
        for (float x : tf.table())
            if (!(x >= 0 && x <= 1))
                std::abort();
        (void)tf.at(std::nan(""));
    } catch (const clearview::InputError&) {
    }
    return 0;
}
