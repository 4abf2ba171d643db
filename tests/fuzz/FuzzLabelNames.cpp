// libFuzzer target: the label validator (io/LabelValues.h): --label-names TSV files, UTF-8
// checks, and stored values (the input's bytes read as 16-bit numbers, halved so that fractions
// occur) as label values. Any input must give names or values, or throw clearview::InputError.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>

#include "core/Error.h"
#include "io/LabelValues.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
    const std::string text(reinterpret_cast<const char*>(data), size);
    try {
        for (const auto& [value, name] : clearview::io::parseLabelNames(text, "fuzz.tsv")) {
            if (value < 1 || value > 65535 || name.empty() || !clearview::io::validUtf8(name))
                std::abort();
        }
    } catch (const clearview::InputError&) {
    }
    if (!clearview::io::validUtf8(clearview::io::sanitizedUtf8(text)))
        std::abort();
    clearview::io::LabelCheck check;
    const std::size_t n = size / 2;
    for (std::size_t i = 0; i < n; ++i) {
        int16_t v;
        std::memcpy(&v, data + 2 * i, 2);
        const double value = (i % 7 == 3) ? v / 2.0 : double(v);
        const uint16_t l = check.take(value, i);
        if (l != 0 && double(l) != value)
            std::abort();
    }
    try {
        check.finish("fuzz.nrrd", {n ? n : 1, 1, 1});
    } catch (const clearview::InputError&) {
    }
    return 0;
}
