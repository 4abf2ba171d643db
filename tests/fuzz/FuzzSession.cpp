// libFuzzer target: session (and preset) JSON. Any input must give a session or cv::InputError.
#include <nlohmann/json.hpp>

#include <cstddef>
#include <cstdint>
#include <string>

#include "app/common/Session.h"
#include "io/data/Error.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
    nlohmann::json j;
    try {
        j = nlohmann::json::parse(std::string(reinterpret_cast<const char*>(data), size));
    } catch (const nlohmann::json::exception&) {
        return 0;
    }
    try {
        const cv::app::Session s = cv::app::sessionFromJson(j, "fuzz.json");
        (void)cv::app::sessionToJson(s).dump();
    } catch (const cv::InputError&) {
    }
    return 0;
}
