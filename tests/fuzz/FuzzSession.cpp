// libFuzzer target: session (and preset) JSON. Any input must give a session or
// clearview::InputError.
#include <nlohmann/json.hpp>

#include <cstddef>
#include <cstdint>
#include <string>

#include "app/common/Session.h"
#include "core/Error.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
    nlohmann::json j;
    try {
        j = nlohmann::json::parse(std::string(reinterpret_cast<const char*>(data), size));
    } catch (const nlohmann::json::exception&) {
        return 0;
    }
    try {
        const clearview::app::Session s = clearview::app::sessionFromJson(j, "fuzz.json");
        (void)clearview::app::sessionToJson(s).dump();
    } catch (const clearview::InputError&) {
    }
    return 0;
}
