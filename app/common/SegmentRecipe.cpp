// The --segment-add recipe read from its text (app/common/MadeSegments.h): apart from the making
// of the mask, so that a session's recipes are checked wherever sessions are read, the fuzzing
// target of sessions included (tests/fuzz), without the readers and the segment preparation.
#include "app/common/MadeSegments.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <sstream>

#include "core/Error.h"

namespace clearview::app {

namespace {

std::optional<double> numberIn(const std::string& text) {
    char* end = nullptr;
    const double v = std::strtod(text.c_str(), &end);
    if (text.empty() || *end != '\0' || !std::isfinite(v))
        return std::nullopt;
    return v;
}

const char* kRules =
    "threshold=LO..HI, seed=X,Y,Z, islands=seeded|largest|all|Vml, margin=MM, fill-holes, "
    "plus=SEGMENT, minus=SEGMENT, within=SEGMENT, hollow=MM, median=MM, opening=MM, closing=MM "
    "or color=#rrggbb";

SegmentRule parseRule(const std::string& recipe, const std::string& text) {
    auto bad = [&](const std::string& why) {
        return UsageError("--segment-add " + recipe + ": rule \"" + text + "\" " + why);
    };
    const auto eq = text.find('=');
    const std::string key = text.substr(0, eq);
    const std::string value = eq == std::string::npos ? std::string() : text.substr(eq + 1);
    SegmentRule r;
    r.text = text;
    auto mm = [&](bool positive) {
        const std::optional<double> v = numberIn(value);
        if (!v || std::abs(*v) > 1000 || (positive && !(*v > 0)))
            throw bad(positive ? "needs millimetres, more than 0 and at most 1000"
                               : "needs millimetres from -1000 to 1000");
        return *v;
    };
    if (key == "threshold") {
        r.kind = SegmentRule::Kind::Threshold;
        const auto dots = value.find("..");
        const std::optional<double> lo =
            dots == std::string::npos ? std::nullopt : numberIn(value.substr(0, dots));
        const std::optional<double> hi =
            dots == std::string::npos ? std::nullopt : numberIn(value.substr(dots + 2));
        if (!lo || !hi)
            throw bad(
                "needs LO..HI, two numbers (HU, or the volume's own values), e.g. "
                "threshold=150..600");
        if (*lo > *hi)
            throw bad("has LO above HI");
        r.range = {*lo, *hi};
    } else if (key == "seed") {
        r.kind = SegmentRule::Kind::Seed;
        std::vector<double> c;
        std::stringstream ss(value);
        for (std::string part; std::getline(ss, part, ',');)
            if (const auto v = numberIn(part))
                c.push_back(*v);
            else
                c.push_back(std::numeric_limits<double>::quiet_NaN());
        if (c.size() != 3 ||
            !std::all_of(c.begin(), c.end(), [](double x) { return std::isfinite(x); }))
            throw bad("needs X,Y,Z, a point in LPS mm, e.g. seed=2,-20,-110");
        r.lps = {c[0], c[1], c[2]};
    } else if (key == "islands") {
        r.kind = SegmentRule::Kind::Islands;
        if (value == "seeded") {
            r.keep = SegmentRule::Keep::Seeded;
        } else if (value == "largest") {
            r.keep = SegmentRule::Keep::Largest;
        } else if (value == "all") {
            r.keep = SegmentRule::Keep::All;
        } else {
            const bool ml = value.size() > 2 && (value.substr(value.size() - 2) == "ml" ||
                                                 value.substr(value.size() - 2) == "mL");
            const std::optional<double> v =
                ml ? numberIn(value.substr(0, value.size() - 2)) : std::nullopt;
            if (!v || *v < 0)
                throw bad(
                    "needs seeded, largest, all or a volume in mL (islands=0.5ml: those "
                    "of 0.5 mL and more)");
            r.keep = SegmentRule::Keep::AtLeast;
            r.number = *v;
        }
    } else if (key == "margin") {
        r.kind = SegmentRule::Kind::Margin;
        r.number = mm(false);
    } else if (key == "fill-holes" && eq == std::string::npos) {
        r.kind = SegmentRule::Kind::FillHoles;
    } else if (key == "plus" || key == "minus" || key == "within") {
        r.kind = key == "plus"    ? SegmentRule::Kind::Plus
                 : key == "minus" ? SegmentRule::Kind::Minus
                                  : SegmentRule::Kind::Within;
        if (value.empty())
            throw bad("needs a segment's name or label value");
        r.segment = value;
    } else if (key == "hollow" || key == "median" || key == "opening" || key == "closing") {
        r.kind = key == "hollow"    ? SegmentRule::Kind::Hollow
                 : key == "median"  ? SegmentRule::Kind::Median
                 : key == "opening" ? SegmentRule::Kind::Opening
                                    : SegmentRule::Kind::Closing;
        r.number = mm(true);
    } else if (key == "color") {
        r.kind = SegmentRule::Kind::Color;
        if (value.size() != 7 || value[0] != '#' ||
            value.find_first_not_of("0123456789abcdefABCDEF", 1) != std::string::npos)
            throw bad("needs #rrggbb");
        for (int c = 0; c < 3; ++c)
            r.color[std::size_t(c)] =
                uint8_t(std::strtol(value.substr(std::size_t(1 + 2 * c), 2).c_str(), nullptr, 16));
    } else {
        throw bad(std::string("is not one of ") + kRules);
    }
    return r;
}

}  // namespace

void checkSegmentName(const std::string& name) {
    const std::string what = "--segment-add: the name \"" + name + "\" ";
    if (name.empty())
        throw UsageError("--segment-add: a new segment needs a name (NAME:RULE[:RULE...])");
    if (name.size() > 64)
        throw UsageError(what + "is longer than 64 characters");
    if (name.find_first_of(":,+=") != std::string::npos)
        throw UsageError(what + "holds one of : , + = (they separate rules and layers)");
    if (std::any_of(name.begin(), name.end(),
                    [](unsigned char c) { return c < 0x20 || c == 0x7f; }))
        throw UsageError(what + "holds control characters");
    if (name.find_first_not_of("0123456789") == std::string::npos)
        throw UsageError(what + "is a number, which segment:N reads as a label value");
    if (name.find_first_not_of(' ') == std::string::npos)
        throw UsageError(what + "is blank");
}

SegmentRecipe parseSegmentRecipe(const std::string& text) {
    SegmentRecipe r;
    r.text = text;
    const auto colon = text.find(':');
    r.name = text.substr(0, colon);
    if (colon == std::string::npos || colon + 1 == text.size())
        throw UsageError("--segment-add " + text +
                         ": expected NAME:RULE[:RULE...], e.g. "
                         "aorta:threshold=150..600:seed=2,-20,-110:islands=seeded");
    checkSegmentName(r.name);
    std::stringstream ss(text.substr(colon + 1));
    bool started = false, seeded = false;
    for (std::string part; std::getline(ss, part, ':');) {
        if (part.empty())
            throw UsageError("--segment-add " + text + ": an empty rule (two ':' in a row)");
        SegmentRule rule = parseRule(text, part);
        using K = SegmentRule::Kind;
        if ((rule.kind == K::Seed || rule.kind == K::Islands) && !started)
            throw UsageError("--segment-add " + text + ": rule \"" + part +
                             "\" needs a segment to work on: give threshold=LO..HI or "
                             "plus=SEGMENT before it");
        if (rule.kind == K::Islands && rule.keep == SegmentRule::Keep::Seeded && !seeded)
            throw UsageError("--segment-add " + text + ": rule \"" + part +
                             "\" keeps the island of a seed: give seed=X,Y,Z before it");
        started = started || rule.kind == K::Threshold || rule.kind == K::Plus;
        seeded = seeded || rule.kind == K::Seed;
        if (rule.kind == K::Color)
            r.color = rule.color;
        r.rules.push_back(rule);
    }
    if (std::none_of(r.rules.begin(), r.rules.end(), [](const SegmentRule& x) {
            return x.kind == SegmentRule::Kind::Threshold || x.kind == SegmentRule::Kind::Plus;
        }))
        throw UsageError("--segment-add " + text +
                         ": the rules make no voxel: give threshold=LO..HI or plus=SEGMENT");
    return r;
}

}  // namespace clearview::app
