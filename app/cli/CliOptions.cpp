#include "app/cli/CliOptions.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <sstream>
#include <tuple>

#include "app/common/ClosestApproach.h"
#include "app/common/ExitCodes.h"
#include "app/common/MadeSegments.h"
#include "app/common/Movie.h"
#include "app/common/Presets.h"
#include "app/common/Session.h"
#include "app/common/SettingsSchema.h"
#include "core/Error.h"
#include "core/Text.h"
#include "io/net/DicomArchive.h"
#include "io/net/DicomNode.h"
#include "io/net/DicomWebArchive.h"

namespace clearview::app {

namespace {

double parseNumber(const std::string& option, const std::string& text) {
    char* end = nullptr;
    const double v = std::strtod(text.c_str(), &end);
    if (text.empty() || *end != '\0' || !std::isfinite(v))
        throw UsageError(option + ": \"" + text + "\" is not a number");
    return v;
}

std::vector<double> parseNumbers(const std::string& option, const std::string& text, std::size_t n,
                                 char sep = ',') {
    std::vector<double> out;
    std::stringstream ss(text);
    std::string part;
    while (std::getline(ss, part, sep))
        out.push_back(parseNumber(option, part));
    if (out.size() != n)
        throw UsageError(option + ": expected " + std::to_string(n) + " numbers separated by '" +
                         std::string(1, sep) + "', got \"" + text + "\"");
    return out;
}

std::array<float, 3> parseColor(const std::string& text) {
    if (text.size() != 7 || text[0] != '#')
        throw UsageError("color=" + text + ": expected #rrggbb");
    std::array<float, 3> c{};
    for (int i = 0; i < 3; ++i) {
        char* end = nullptr;
        const std::string hex = text.substr(std::size_t(1 + 2 * i), 2);
        const long v = std::strtol(hex.c_str(), &end, 16);
        if (*end != '\0')
            throw UsageError("color=" + text + ": expected #rrggbb");
        c[std::size_t(i)] = float(v) / 255.0f;
    }
    return c;
}

// --slice ORIENTATION[:INDEX|:X,Y,Z] (docs/CLI.md, "Slices for reports").
CliOptions::SliceRequest parseSliceSpec(const std::string& text) {
    const std::string expected =
        "--slice: expected axial|coronal|sagittal|oblique, then :INDEX (a slice number from 0) "
        "or :X,Y,Z (an LPS point in mm), e.g. axial:57; got \"" +
        text + "\"";
    CliOptions::SliceRequest r;
    r.text = text;
    const auto colon = text.find(':');
    const auto o = orientationNamed(text.substr(0, colon));
    if (!o)
        throw UsageError(expected);
    r.orientation = *o;
    if (colon == std::string::npos)
        return r;
    const std::string at = text.substr(colon + 1);
    if (at.find(',') != std::string::npos) {
        const auto v = parseNumbers("--slice", at, 3);
        r.lps = Vec3{v[0], v[1], v[2]};
        return r;
    }
    char* end = nullptr;
    const long k = std::strtol(at.c_str(), &end, 10);
    if (at.empty() || *end != '\0' || k < 0 || k > 1000000)
        throw UsageError(expected);
    if (r.orientation == SliceOrientation::Oblique)
        throw UsageError("--slice " + text +
                         ": the oblique plane has no slice numbers; give oblique:X,Y,Z (an LPS "
                         "point) or oblique alone (through the hotspot)");
    r.index = int(k);
    return r;
}

// "skin|bone|diffuse|gooch"
std::string alternatives(std::span<const std::string_view> names) {
    std::string out;
    for (std::string_view n : names)
        out += (out.empty() ? "" : "|") + std::string(n);
    return out;
}

// "skin-bone, organs, vessels"
std::string presetNames(const std::vector<PresetInfo>& presets) {
    std::string out;
    for (const PresetInfo& p : presets)
        out += (out.empty() ? "" : ", ") + p.id;
    return out;
}

// docs/CLI.md, "Options the input cannot take": refused before anything is read or rendered,
// naming the option, as bad input (the same exit status as when the study shows it).
void refuseWhatTheInputCannotTake(const CliOptions& o) {
    if (o.batch)
        return;  // each job's input is the list's, checked by its own run
    if (o.annotateLegend && o.study.labelsFile.empty() && o.study.segmentRecipes.empty() &&
        o.study.sample != "abdomen")
        throw InputError(
            "--annotate-legend lists the focus segments: the input has no label map "
            "(--labels FILE) and no --segment-add");
    const bool volumeFile = !o.study.volumeFile.empty() || o.study.sample == "abdomen";
    if (!volumeFile)
        return;
    const std::string input = !o.study.volumeFile.empty()
                                  ? "the volume file " + o.study.volumeFile
                                  : "the sample \"abdomen\" (a volume file)";
    auto refuse = [&](const std::string& option, const std::string& why) {
        throw InputError(option + " " + why + ": the input must be a DICOM series, not " + input);
    };
    if (!o.dicomSc.empty())
        refuse("--dicom-sc", "files the image into the source study");
    if (!o.exportSeg.empty())
        refuse("--export-seg", "files the segments into the source study");
    if (!o.study.series.empty())
        refuse("--series", "picks a series of a DICOM folder");
    if (o.study.fillGaps)
        refuse("--fill-gaps", "interpolates missing slices of a DICOM series");
}

// Options that name one study, one output or one study's report: each job of a batch has its own
// input, output and session in the list, and the summary gives each job's time.
const char* notInBatch(const std::string& option) {
    static const std::vector<std::pair<std::vector<std::string>, const char*>> reasons = {
        {{"--out"}, "each job's output is the list's second column"},
        {{"--dicom", "--volume", "--sample", "--study"},
         "each job's input is the list's first column"},
        {{"--find"}, "it searches an archive: run it alone"},
        {{"--store-check", "--store-rebuild"}, "it works on the study store: run it alone"},
        {{"--job-session"}, "each job's session is the list's third column"},
        {{"--dicom-sc", "--save-session", "--export-stl", "--movie", "--save-segments",
          "--export-seg"},
         "it names one output file, and a batch writes one a job"},
        {{"--info", "--probe-lps", "--measure"},
         "it reports on one study: run it on that study alone"},
        {{"--timing", "--frames", "--hotspot-frames"},
         "it times one study: the batch summary gives each job's seconds"}};
    for (const auto& [options, reason] : reasons)
        if (std::find(options.begin(), options.end(), option) != options.end())
            return reason;
    return nullptr;
}

// The value of the option args[i]: the next argument, i moved onto it; UsageError when the
// option is the last argument.
const std::string& optionValue(const std::vector<std::string>& args, std::size_t& i) {
    if (i + 1 >= args.size())
        throw UsageError(args[i] + " needs a value");
    return args[++i];
}

// --batch LIST.tsv [--batch-part K/N|slurm] [--job-timeout S] [--batch-parallel N] and the
// options every job gets, which are checked here as one job's would be.
CliOptions parseBatchCommandLine(const std::vector<std::string>& args) {
    CliOptions o;
    BatchOptions b;
    std::vector<std::string> rest;
    for (std::size_t i = 0; i < args.size(); ++i) {
        const std::string& a = args[i];
        auto value = [&]() -> const std::string& { return optionValue(args, i); };
        if (a == "--help" || a == "-h") {
            o.help = true;
            return o;
        }
        if (a == "--batch") {
            if (!b.listFile.empty())
                throw UsageError("--batch: give one list file");
            b.listFile = value();
            if (b.listFile.empty())
                throw UsageError("--batch: the list file's name is empty");
        } else if (a == "--batch-part") {
            const std::string& v = value();
            if (v == "slurm") {
                std::tie(b.part, b.parts) = slurmArrayPart();
                continue;
            }
            const auto slash = v.find('/');
            const std::string bad =
                "--batch-part: expected K/N with 1 <= K <= N (e.g. 2/8) or "
                "slurm, got \"" +
                v + "\"";
            if (slash == std::string::npos)
                throw UsageError(bad);
            char* end = nullptr;
            const long k = std::strtol(v.substr(0, slash).c_str(), &end, 10);
            if (slash == 0 || *end != '\0')
                throw UsageError(bad);
            const long n = std::strtol(v.substr(slash + 1).c_str(), &end, 10);
            if (slash + 1 == v.size() || *end != '\0' || k < 1 || n < 1 || k > n || n > 1000000)
                throw UsageError(bad);
            b.part = int(k);
            b.parts = int(n);
        } else if (a == "--job-timeout") {
            b.jobTimeoutSeconds = parseNumber(a, value());
            if (!(b.jobTimeoutSeconds > 0 && b.jobTimeoutSeconds <= 7 * 86400))
                throw UsageError("--job-timeout: seconds, more than 0 and at most a week");
        } else if (a == "--batch-parallel") {
            const double n = parseNumber(a, value());
            if (!(n >= 1 && n <= 256) || n != std::floor(n))
                throw UsageError("--batch-parallel: a whole number of jobs from 1 to 256");
            b.parallel = int(n);
        } else if (const char* reason = notInBatch(a)) {
            throw UsageError(a + " makes no sense with --batch: " + reason);
        } else {
            b.force |= a == "--force";
            rest.push_back(a);
        }
    }
    // The options every job gets, checked once now as one job's (a bad one is a usage error of
    // the batch, not a failure of every job).
    std::vector<std::string> check = rest;
    check.insert(check.end(), {"--out", "batch-check.png"});
    parseCommandLine(check);
    b.jobArgs = rest;
    o.batch = b;
    return o;
}

// The archive options together (docs/CLI.md, Archives).
void checkArchiveOptions(CliOptions& o) {
    const ArchiveOptions& a = o.archive;
    if ((!a.find.empty() || a.send) && a.pacs.empty() && a.dicomweb.empty())
        throw UsageError(std::string(a.send ? "--send" : "--find") +
                         " needs the archive: --pacs AET@HOST:PORT or --dicomweb URL");
    if (!a.pacs.empty() && !a.dicomweb.empty())
        throw UsageError("give --pacs or --dicomweb, not both");
    if (!a.dicomweb.empty() && a.association.movePort != 0)
        throw UsageError("--move-port is for C-MOVE from a --pacs node, not --dicomweb");
    if (!a.find.empty() && !a.study.empty())
        throw UsageError("give --find or --study, not both");
    if (a.send && o.dicomSc.empty() && o.exportSeg.empty())
        throw UsageError(
            "--send stores the --dicom-sc or --export-seg file: give --dicom-sc FILE.dcm or "
            "--export-seg FILE.dcm");
    if (!a.study.empty() &&
        (!o.study.dicomFolder.empty() || !o.study.volumeFile.empty() || !o.study.sample.empty()))
        throw UsageError("--study is the input: give it or --dicom/--volume/--sample, not both");
    if (o.storeCheck && o.storeRebuild)
        throw UsageError("give --store-check or --store-rebuild, not both");
    if ((o.storeCheck || o.storeRebuild) &&
        (!a.study.empty() || !a.find.empty() || a.send || !o.study.dicomFolder.empty() ||
         !o.study.volumeFile.empty() || !o.study.sample.empty() || o.info || !o.outPng.empty() ||
         !o.dicomSc.empty() || !o.movie.empty() || o.timing || !o.measures.empty() ||
         !o.sessionOut.empty() || !o.stlExports.empty() || !o.closest.empty() ||
         !o.saveSegments.empty() || !o.exportSeg.empty()))
        throw UsageError(std::string(o.storeCheck ? "--store-check" : "--store-rebuild") +
                         " works on the study store alone: give it with --store DIR only");
    o.archiveOnly = !a.study.empty() && !o.info && o.outPng.empty() && o.dicomSc.empty() &&
                    !o.timing && o.measures.empty() && o.sessionOut.empty() &&
                    o.stlExports.empty() && o.closest.empty() && o.saveSegments.empty() &&
                    o.exportSeg.empty();
}

}  // namespace

render::Layer parseLayerSpec(const std::string& spec, render::LayerRole role, bool* colorGiven) {
    std::vector<std::string> parts;
    std::stringstream ss(spec);
    std::string part;
    while (std::getline(ss, part, ','))
        parts.push_back(part);
    if (parts.empty())
        throw UsageError("empty layer specification");
    render::Layer layer;
    layer.role = role;
    const bool focus = role == render::LayerRole::Focus;
    layer.shader = focus ? render::SurfaceShader::Bone : render::SurfaceShader::Skin;
    const std::string& source = parts[0];
    if (source.rfind("iso:", 0) == 0) {
        layer.isoHu = checkOption(Setting::IsoHu, parseNumber("iso", source.substr(4)), source);
    } else if (source.rfind("segment:", 0) == 0 && source.size() > 8) {
        layer.source = render::LayerSource::Segment;
        layer.name = source.substr(8);
        layer.shader = render::SurfaceShader::Diffuse;
    } else if (source == "volume") {
        layer.source = render::LayerSource::Volume;
    } else if (source.rfind("mesh:", 0) == 0 && source.size() > 5) {
        layer.source = render::LayerSource::Mesh;
        layer.meshPath = source.substr(5);
        layer.shader = render::SurfaceShader::Diffuse;
    } else {
        throw UsageError("layer \"" + source +
                         "\": expected iso:HU, segment:NAME, volume or mesh:FILE");
    }
    if (colorGiven)
        *colorGiven = false;
    for (std::size_t i = 1; i < parts.size(); ++i) {
        const auto eq = parts[i].find('=');
        const std::string key = parts[i].substr(0, eq);
        const std::string value = eq == std::string::npos ? "" : parts[i].substr(eq + 1);
        if (key == "shader") {
            if (!render::parseEnum(value, layer.shader))
                throw UsageError("shader=" + value + ": expected " +
                                 render::namesInWords<render::SurfaceShader>());
        } else if (key == "color") {
            layer.color = parseColor(value);
            if (colorGiven)
                *colorGiven = true;
        } else if (key == "opacity") {
            char* end = nullptr;
            const double a = std::strtod(value.c_str(), &end);
            if (value.empty() || *end != '\0' || !(a >= 0 && a <= 1))
                throw UsageError("opacity=" + value + ": expected a number from 0 to 1");
            layer.opacity = float(a);
        } else if (key == "tf" && layer.source == render::LayerSource::Volume) {
            layer.transferFunction = value;
        } else {
            throw UsageError(
                "layer option \"" + parts[i] +
                "\": expected shader=..., color=#rrggbb, opacity=0..1 or, for volume, tf=...");
        }
    }
    return layer;
}

CliOptions parseCommandLine(const std::vector<std::string>& args) {
    if (std::find(args.begin(), args.end(), "--batch") != args.end())
        return parseBatchCommandLine(args);
    CliOptions o;
    // A session file gives the starting point; the options below override it.
    for (std::size_t i = 0; i + 1 < args.size(); ++i) {
        if (args[i] == "--session")
            o.sessionIn = args[i + 1];
        if (args[i] == "--job-session")
            o.jobSession = args[i + 1];
    }
    bool hotspotFromSession = false;
    if (!o.sessionIn.empty()) {
        const Session s = readSession(o.sessionIn);
        o.sessionRead = s;
        o.study = s.study;
        o.view = s.view;
        o.width = s.width;
        o.height = s.height;
        o.radiusGiven = true;
        o.distanceScaleGiven = true;
        o.layerIsDefault.assign(o.view.layers.size(), false);
        if (s.view.hasFocusPoint) {
            o.hotspotLps = s.view.focusPoint;
            hotspotFromSession = true;
        }
        o.layerColorGiven.assign(o.view.layers.size(), true);
    }
    auto newInput = [&o] {  // an input on the command line replaces the session's
        o.study.dicomFolder.clear();
        o.study.volumeFile.clear();
        o.study.sample.clear();
        o.study.series.clear();
    };
    std::vector<render::Layer> layers;
    std::vector<bool> layerColorGiven;
    bool presetGiven = false;
    bool movieHotspotGiven = false;
    std::optional<std::array<double, 2>> hotspotGiven;  // pixels, checked against the final size
    std::vector<std::array<double, 2>> measuresGiven;
    std::optional<double> slabMm;
    std::optional<SlabMode> slabMode;
    std::optional<std::array<double, 2>> windowGiven;
    for (std::size_t i = 0; i < args.size(); ++i) {
        const std::string& a = args[i];
        auto value = [&]() -> const std::string& { return optionValue(args, i); };
        auto number = [&]() { return parseNumber(a, value()); };
        // A row of the settings schema (app/common/SettingsSchema.h) the option sets.
        auto schemaValue = [&]() {
            const SettingRow* row = findSettingByOption(a);
            return parseOptionValue(*row, row->type == SettingType::Bool ? std::string() : value(),
                                    a);
        };
        if (a == "--help" || a == "-h")
            o.help = true;
        else if (a == "--session" || a == "--job-session")
            value();  // read above
        else if (a == "--batch-part" || a == "--job-timeout" || a == "--batch-parallel")
            throw UsageError(a + " goes with --batch LIST.tsv");
        else if (a == "--save-session")
            o.sessionOut = value();
        else if (a == "--dicom") {
            newInput();
            o.study.dicomFolder = value();
        } else if (a == "--series")
            o.study.series = value();
        else if (a == "--volume") {
            newInput();
            o.study.volumeFile = value();
        } else if (a == "--labels")
            o.study.labelsFile = value();
        else if (a == "--slice")
            o.slice = parseSliceSpec(value());
        else if (a == "--slab") {
            const double mm = number();
            if (!(mm >= 0 && mm <= kMaxSlabMm))
                throw UsageError(
                    "--slab: the slab's thickness in mm, from 0 (the slice alone) to " +
                    formatNumber(kMaxSlabMm));
            slabMm = mm;
        } else if (a == "--slab-mode") {
            const std::string& v = value();
            slabMode = slabModeNamed(v);
            if (!slabMode)
                throw UsageError("--slab-mode: \"" + v +
                                 "\" is no slab mode (expected mip, minip or mean)");
        } else if (a == "--window") {
            const auto v = parseNumbers(a, value(), 2);
            const SettingRange& w = settingRange(Setting::SliceWindow);
            const SettingRange& l = settingRange(Setting::SliceLevel);
            if (!(v[0] >= w.min && v[0] <= w.max))
                throw UsageError("--window: the width W of W,L (HU) from " + formatNumber(w.min) +
                                 " to " + formatNumber(w.max) + ", got " + formatNumber(v[0]));
            if (!(v[1] >= l.min && v[1] <= l.max))
                throw UsageError("--window: the level L of W,L (HU) from " + formatNumber(l.min) +
                                 " to " + formatNumber(l.max) + ", got " + formatNumber(v[1]));
            windowGiven = std::array<double, 2>{v[0], v[1]};
        } else if (a == "--label-names")
            o.study.labelNames = value();
        else if (a == "--remove-table")
            o.study.removeTable = true;
        else if (a == "--fill-gaps")
            o.study.fillGaps = true;
        else if (a == "--sample") {
            newInput();
            o.study.sample = value();
        } else if (a == "--context" || a == "--focus") {
            bool colorGiven = false;
            layers.push_back(parseLayerSpec(
                value(), a == "--focus" ? render::LayerRole::Focus : render::LayerRole::Context,
                &colorGiven));
            layerColorGiven.push_back(colorGiven);
        } else if (a == "--preset") {
            const std::string& id = value();
            const auto builtIn = builtInPresets();
            const bool known = std::any_of(builtIn.begin(), builtIn.end(),
                                           [&](const PresetInfo& p) { return p.id == id; });
            if (!known && (id.size() < 5 || id.substr(id.size() - 5) != ".json"))
                throw UsageError("--preset: \"" + id + "\" is no preset (there are: " +
                                 presetNames(builtIn) + ", or a preset FILE.json)");
            presetGiven = true;
            o.preset = id == "skin-bone" ? std::string() : id;
        } else if (a == "--hotspot") {
            const auto v = parseNumbers(a, value(), 2);
            hotspotGiven = std::array<double, 2>{v[0], v[1]};
            o.hotspotPixel =
                std::array<int, 2>{0, 0};  // placed below, once the image size is known
            if (hotspotFromSession)
                o.hotspotLps.reset();
            hotspotFromSession = false;
        } else if (a == "--hotspot-lps") {  // the hotspot_lps row, placed in main.cpp
            const std::vector<double> v = schemaValue().numbers;
            o.hotspotLps = Vec3{v[0], v[1], v[2]};
            hotspotFromSession = false;
        } else if (a == "--closest") {
            o.closest = parseClosestSegments(value());
        } else if (a == "--clip-plane") {
            const auto v = parseNumbers(a, value(), 6);
            for (double c : v)
                checkOption(Setting::HotspotLpsMm, c, a);
            const Vec3 n{v[3], v[4], v[5]};
            if (!(length(n) > 1e-9))
                throw UsageError("--clip-plane: X,Y,Z,NX,NY,NZ with a normal that is not zero");
            if (int(o.view.clipPlanes.size()) >= render::ViewSettings::kMaxClipPlanes)
                throw UsageError("--clip-plane: at most " +
                                 std::to_string(render::ViewSettings::kMaxClipPlanes) + " planes");
            o.view.clipPlanes.push_back({{v[0], v[1], v[2]}, normalize(n)});
        } else if (a == "--out")
            o.outPng = value();
        else if (a == "--dicom-sc")
            o.dicomSc = value();
        else if (a == "--export-stl") {
            const std::string& v = value();
            const auto eq = v.find('=');
            if (eq == std::string::npos || eq == 0 || eq + 1 == v.size())
                throw UsageError("--export-stl: expected SEGMENT=FILE.stl, e.g. liver=liver.stl");
            o.stlExports.emplace_back(v.substr(0, eq), v.substr(eq + 1));
        } else if (a == "--segment-add") {
            // docs/CLI.md, Making segments: parsed now (a bad rule is bad usage), made on the
            // volume's grid when the study is loaded (app/common/MadeSegments.h).
            const std::string& recipe = value();
            const std::string name = parseSegmentRecipe(recipe).name;
            for (const std::string& earlier : o.study.segmentRecipes)
                if (parseSegmentRecipe(earlier).name == name)
                    throw UsageError("--segment-add " + recipe + ": a segment named \"" + name +
                                     "\" is added twice");
            o.study.segmentRecipes.push_back(recipe);
        } else if (a == "--save-segments")
            o.saveSegments = value();
        else if (a == "--export-seg")
            o.exportSeg = value();
        else if (a == "--force")
            o.force = true;
        else if (a == "--annotate")
            o.annotate = true;
        else if (a == "--annotate-patient")
            o.annotate = o.annotatePatient = true;
        else if (a == "--annotate-header")
            o.annotate = o.annotateHeader = true;
        else if (a == "--annotate-legend")
            o.annotate = o.annotateLegend = true;
        else if (a == "--movie-hotspot") {
            const std::string& mode = value();
            if (mode != "fixed" && mode != "follow")
                throw UsageError(
                    "--movie-hotspot: fixed (the hotspot stays at its point in the "
                    "patient) or follow (on the focus under the image's centre), "
                    "not \"" +
                    mode + "\"");
            o.movieFollow = mode == "follow";
            movieHotspotGiven = true;
        } else if (a == "--movie") {
            o.movie = value();
            const std::string ext =
                o.movie.size() >= 4 ? o.movie.substr(o.movie.size() - 4) : std::string();
            if (ext != ".mp4" && ext != ".MP4")
                throw UsageError(
                    "--movie: the movie is written as H.264 in MP4: give FILE.mp4, "
                    "not \"" +
                    o.movie + "\"");
        } else if (a == "--info")
            o.info = true;
        else if (a == "--probe-lps") {
            const auto v = parseNumbers(a, value(), 3);
            o.probes.push_back({v[0], v[1], v[2]});
        } else if (a == "--timing")
            o.timing = true;
        else if (a == "--frames")
            o.frames = int(schemaValue().numbers[0]);
        else if (a == "--hotspot-frames")
            o.hotspotFrames = int(schemaValue().numbers[0]);
        else if (a == "--measure") {
            const auto v = parseNumbers(a, value(), 2);
            measuresGiven.push_back({v[0], v[1]});
        } else if (a == "--volume-budget") {
            const double mb = number();
            if (!(mb >= 1 && mb <= 1 << 20) || mb != std::floor(mb))
                throw UsageError("--volume-budget: whole megabytes, from 1 to 1048576");
            o.volumeBudgetBytes = std::size_t(mb) << 20;
        } else if (a == "--pacs") {
            o.archive.pacs = value();
            io::net::parseDicomNode(o.archive.pacs);
        } else if (a == "--dicomweb") {
            o.archive.dicomweb = io::net::checkDicomWebUrl(value(), a);
        } else if (a == "--aet") {
            o.archive.association.ourAet = value();
            io::net::checkAeTitle(o.archive.association.ourAet, a);
        } else if (a == "--timeout" || a == "--move-port") {
            const double v = number();
            const bool timeout = a == "--timeout";
            if (v != std::floor(v) || v < 1 || v > (timeout ? 3600 : 65535))
                throw UsageError(a + (timeout ? ": whole seconds, from 1 to 3600"
                                              : ": a port number, from 1 to 65535"));
            (timeout ? o.archive.association.timeoutSeconds : o.archive.association.movePort) =
                int(v);
        } else if (a == "--limit" || a == "--max-instance-mb" || a == "--max-transfer-mb") {
            // docs/CLI.md, Archives: the most studies --find lists; the largest instance and
            // the most one retrieve's answer may bring.
            const double v = number();
            const bool limit = a == "--limit";
            const double most = limit ? 100000 : 1 << 22;
            if (v != std::floor(v) || v < 1 || v > most)
                throw UsageError(a + (limit ? ": a whole number of studies, from 1 to 100000"
                                            : ": whole megabytes, from 1 to 4194304"));
            if (limit)
                o.archive.limit = int(v);
            else
                (a == "--max-instance-mb" ? o.archive.association.maxInstanceBytes
                                          : o.archive.association.maxTransferBytes) =
                    std::uint64_t(v) << 20;
        } else if (a == "--find") {
            const std::string& v = value();
            const auto eq = v.find('=');
            if (eq == std::string::npos || eq == 0)
                throw UsageError("--find: expected KEY=VALUE, e.g. PatientID=12345");
            io::net::checkFindKey(v.substr(0, eq), v.substr(eq + 1));
            o.archive.find.emplace_back(v.substr(0, eq), v.substr(eq + 1));
        } else if (a == "--study") {
            o.archive.study = value();
            if (!io::net::isDicomUid(o.archive.study))
                throw UsageError("--study: \"" + io::net::remoteText(o.archive.study, 80) +
                                 "\" is not a Study Instance UID (digits in components one dot "
                                 "apart, at most 64 characters)");
        } else if (a == "--send")
            o.archive.send = true;
        else if (a == "--store-check")
            o.storeCheck = true;
        else if (a == "--store-rebuild")
            o.storeRebuild = true;
        else if (a == "--store") {
            o.archive.store = value();
            if (o.archive.store.empty())
                throw UsageError("--store: the folder's name is empty");
        } else if (!rowsOfOption(a).empty()) {
            // Every other setting: parsed, ranged and set by its row (one or, --rotate, several).
            const std::string text =
                findSettingByOption(a)->type == SettingType::Bool ? std::string() : value();
            Session s{o.study, o.view, o.width, o.height};
            for (const auto& [row, v] : parseOptionValues(a, text)) {
                row->set(s, v);
                o.settingsGiven.emplace_back(row->key);
                o.radiusGiven |= row->key == "radius_mm";
                o.distanceScaleGiven |= row->key == "distance_scale_mm";
            }
            o.view = s.view;
            o.width = s.width;
            o.height = s.height;
            o.sizeGiven |= a == "--size";
        } else
            throw UsageError("unknown option \"" + a + "\" (see --help)");
    }
    if (o.frames < 0 || o.hotspotFrames < 0)
        throw UsageError("--frames and --hotspot-frames count from 0");
    if (movieHotspotGiven && o.movie.empty())
        throw UsageError("--movie-hotspot goes with --movie FILE.mp4");
    if (!o.movie.empty()) {
        try {
            checkMovieRequest(o.width, o.height, o.frames ? o.frames : kDefaultMovieFrames);
        } catch (const UsageError& e) {
            throw UsageError(std::string("--movie: ") + e.what());
        }
    }
    if (!layers.empty()) {
        if (presetGiven)
            throw UsageError("--preset cannot be combined with --context/--focus");
        // A lone --focus keeps the preset's context (the skin), a lone --context its focus (the
        // bone): one layer given never silently drops the other.
        const std::vector<render::Layer> preset = skinBonePreset().layers;
        std::vector<bool> isDefault(layers.size(), false);
        auto has = [&](render::LayerRole role) {
            return std::any_of(layers.begin(), layers.end(),
                               [&](const render::Layer& l) { return l.role == role; });
        };
        if (!has(render::LayerRole::Context)) {
            layers.insert(layers.begin(), preset[0]);
            layerColorGiven.insert(layerColorGiven.begin(), true);
            isDefault.insert(isDefault.begin(), true);
        }
        if (!has(render::LayerRole::Focus)) {
            layers.push_back(preset[1]);
            layerColorGiven.push_back(true);
            isDefault.push_back(true);
        }
        if (int(layers.size()) > render::ViewSettings::kMaxLayers)
            throw UsageError("at most " + std::to_string(render::ViewSettings::kMaxLayers) +
                             " layers");
        o.view.layers = layers;
        o.layerColorGiven = layerColorGiven;
        o.layerIsDefault = isDefault;
    } else if (presetGiven) {
        o.view.layers = skinBonePreset().layers;
        o.layerColorGiven.assign(o.view.layers.size(), true);
        o.layerIsDefault.assign(o.view.layers.size(), true);
    }
    // A job's session of a batch: its settings override the command line's, but for the input,
    // which is the list's. The study's other fields the session gives replace the command line's.
    if (!o.jobSession.empty()) {
        const Session s = readSession(o.jobSession);
        o.sessionRead = s;
        if (!s.study.series.empty())
            o.study.series = s.study.series;
        if (!s.study.labelsFile.empty())
            o.study.labelsFile = s.study.labelsFile;
        if (!s.study.labelNames.empty())
            o.study.labelNames = s.study.labelNames;
        o.study.removeTable |= s.study.removeTable;
        o.study.fillGaps |= s.study.fillGaps;
        o.view = s.view;
        o.width = s.width;
        o.height = s.height;
        o.radiusGiven = o.distanceScaleGiven = true;
        o.layerIsDefault.assign(o.view.layers.size(), false);
        o.layerColorGiven.assign(o.view.layers.size(), true);
        if (s.view.hasFocusPoint) {
            o.hotspotLps = s.view.focusPoint;
            o.hotspotPixel.reset();
            hotspotGiven.reset();
            hotspotFromSession = true;
        }
    }
    // Output pixels lie in the image (a far-off number is refused, not converted).
    auto pixel = [&o](const char* option, const std::array<double, 2>& p) {
        if (!(p[0] >= -0.5 && p[0] < o.width - 0.5 && p[1] >= -0.5 && p[1] < o.height - 0.5))
            throw UsageError(std::string(option) + ": pixel (" + formatNumber(p[0]) + ", " +
                             formatNumber(p[1]) + ") lies outside the " + std::to_string(o.width) +
                             "x" + std::to_string(o.height) + " image (x from 0 to " +
                             std::to_string(o.width - 1) + ", y from 0 to " +
                             std::to_string(o.height - 1) + ")");
        return std::array<int, 2>{int(std::lround(p[0])), int(std::lround(p[1]))};
    };
    if (hotspotGiven)
        o.hotspotPixel = pixel("--hotspot", *hotspotGiven);
    for (const auto& m : measuresGiven)
        o.measures.push_back(pixel("--measure", m));
    if (o.hotspotPixel && o.hotspotLps)
        throw UsageError("give --hotspot or --hotspot-lps, not both");
    if (!o.closest.empty() && (o.hotspotPixel || (o.hotspotLps && !hotspotFromSession)))
        throw UsageError(
            "--closest places the hotspot itself: give it or --hotspot/--hotspot-lps, not both");
    // The slice's settings: the session's where the command line gives none.
    o.slab = o.sessionRead.sliceViews.slab;
    o.sliceWindow = o.sessionRead.sliceWindow;
    o.sliceLevel = o.sessionRead.sliceLevel;
    if (slabMm)
        o.slab.thicknessMm = *slabMm;
    if (slabMode)
        o.slab.mode = *slabMode;
    if (windowGiven) {
        o.sliceWindow = (*windowGiven)[0];
        o.sliceLevel = (*windowGiven)[1];
    }
    if (!o.slice && (slabMm || slabMode || windowGiven))
        throw UsageError(std::string(slabMm     ? "--slab"
                                     : slabMode ? "--slab-mode"
                                                : "--window") +
                         " is for a slice image: give --slice too, e.g. --slice axial:57");
    if (o.slice) {
        if (o.outPng.empty() && o.dicomSc.empty())
            throw UsageError("--slice " + o.slice->text +
                             ": give --out FILE.png or --dicom-sc FILE.dcm");
        for (const auto& [given, option] :
             {std::pair{!o.movie.empty(), "--movie"}, std::pair{o.timing, "--timing"},
              std::pair{!o.measures.empty(), "--measure"},
              std::pair{!o.closest.empty(), "--closest"}, std::pair{o.info, "--info"},
              std::pair{!o.sessionOut.empty(), "--save-session"},
              std::pair{o.annotateHeader, "--annotate-header"}})
            if (given)
                throw UsageError(std::string(option) +
                                 " is for the 3D image: --slice makes a slice image instead");
    }
    checkArchiveOptions(o);
    refuseWhatTheInputCannotTake(o);
    if (!o.info && !o.help && o.outPng.empty() && o.dicomSc.empty() && o.movie.empty() &&
        !o.timing && o.measures.empty() && o.sessionOut.empty() && o.stlExports.empty() &&
        o.closest.empty() && o.archive.find.empty() && !o.archiveOnly && !o.storeCheck &&
        !o.storeRebuild && o.saveSegments.empty() && o.exportSeg.empty())
        throw UsageError(
            "nothing to do: give --out FILE.png, --movie FILE.mp4, --info, --timing, --measure, "
            "--closest, --save-session, --save-segments or --export-seg");
    return o;
}

const std::string& usageText() {
    static const std::string text =
        std::string(R"(clearview-render: ClearView focus+context images of a CT, without a window.

Input:   --dicom DIR [--series UID|N] | --volume FILE | --sample head|abdomen
         [--labels FILE] [--label-names FILE]        (default: the bundled sample "head")
         [--remove-table] (what is not connected to the body, e.g. the CT table, becomes air)
         [--fill-gaps] (stretches of a series without slices, wider than twice its slice
         distance, are interpolated instead of shown as no data; said in the header)
Layers:  --context SPEC --focus SPEC, front to back (a lone --focus keeps the default skin
         context, a lone --context the default bone focus); SPEC: iso:HU |
         segment:NAME|LABEL[+...] |
         volume[,tf=ct-soft-tissue|ct-bone|ct-angio|FILE.json] | mesh:FILE.stl|obj|ply
         [,shader=)") +
        alternatives(render::enumNames<render::SurfaceShader>()) +
        R"(][,color=#rrggbb][,opacity=0..1]
         --preset skin-bone|organs|vessels|FILE.json (the window's View > Presets; default
         skin-bone: skin -500 HU context, bone 200 HU focus, fitted to the histogram where the
         values are not Hounsfield units; organs: the abdominal organs the label map names,
         vessels: its vessels as one red surface; the settings given here stand over it)
Hotspot: --hotspot X,Y (the focus hit under that output pixel, origin top-left)
         --closest SEGMENT[,SEGMENT] (where SEGMENT comes closest to the first iso or segment
         context surface, or to the second SEGMENT; the hotspot goes on that context surface,
         or midway between the two segments; closest: {distance_mm, lps_a on the first
         segment, lps_b on the other} joins the JSON on stdout)
Cropping: --clip-plane X,Y,Z,NX,NY,NZ (keeps (P - X) . N >= 0; repeatable)
Memory:  --volume-budget MB (GPU memory for the volume, default 2048: a larger one is shown
         averaged over voxel blocks, with a notice; so is one beyond the GPU's 3D texture limit)
Output:  --out FILE.png [--force] [--dicom-sc FILE.dcm]
         [--annotate] (orientation letters, scale bar at the hotspot's depth)
         [--annotate-patient] (also the patient's name and ID: patient data, only when asked)
         [--annotate-header] (also a header block: modality, study date, series, the view
         direction, the layers, the hotspot's radius, the cut faces' window/level; implies
         --annotate; beside the body, or in a strip added above the image where it has no
         room there: never over what was drawn)
         [--annotate-legend] (also a legend of the focus segments: colour, name, volume in mL;
         placed as the header; implies --annotate)
Slice:   --slice axial|coronal|sagittal|oblique[:INDEX|:X,Y,Z] (instead of the 3D image, one
         slice view as the window draws it, radiological convention: by slice index from 0, or
         through an LPS point, else through --hotspot-lps or the volume's centre; oblique faces
         the camera; one pixel a voxel unless --size; with --labels the segments over it,
         --annotate the letters, --dicom-sc a Secondary Capture)
         [--slab MM] (a thick slab about it, 0 to 500, default 0: the voxel slices within
         +-MM/2) [--slab-mode mip|minip|mean] (default mip)
         [--window W,L] (HU, default the session's, else 400,40)
Movie:   --movie FILE.mp4 [--frames N] (H.264 at 24 frames a second, default 72 frames: one
         turn of the camera about the patient's superior axis from the view asked, the hotspot
         staying at its point in the patient; frame i at azimuth + 360 i/N degrees, so that it
         loops; --annotate* burns the annotations into every frame; even width and height;
         with a header or legend the frames are taller by their strip)
         [--movie-hotspot fixed|follow] (fixed, the default: the hotspot stays at its point in
         the patient; follow: in every frame on the focus under the image's centre, the
         frames' points as movie_hotspots_lps in the JSON on stdout)
Surface: --export-stl SEGMENT=FILE.stl (a segment's smooth surface in LPS mm; repeatable)
Segments: --segment-add NAME:RULE[:RULE...] (repeatable, in order: a new segment on the
         volume's grid, usable at once as segment:NAME; rules threshold=LO..HI (HU, or the
         volume's own values), seed=X,Y,Z (LPS mm: keep the part connected to it),
         islands=seeded|largest|all|Vml, margin=MM (negative shrinks), fill-holes,
         plus=SEGMENT, minus=SEGMENT, within=SEGMENT, hollow=MM, median=MM, opening=MM,
         closing=MM, color=#rrggbb; e.g. aorta:threshold=150..600:seed=2,-20,-110)
         --save-segments FILE.seg.nrrd (every segment, names and colours, for 3D Slicer)
         --export-seg FILE.dcm (every segment as a DICOM Segmentation in the source study,
         referencing its slices; with --send also to the archive)
Session: --session FILE.json (every setting; options given here override it)
         --save-session FILE.json (every setting of this run, the hotspot as placed)
Batch:   --batch LIST.tsv (one job a line: INPUT<TAB>OUT.png[<TAB>SESSION.json]; INPUT a DICOM
         folder or a volume file; relative paths from the list's folder; the other options
         apply to every job, a job's session overrides them; a job whose OUT.png exists is
         skipped; one JSON summary {jobs, ok, skipped, failed: [{line, input, error}], ...})
         [--batch-part K/N|slurm] (every N-th job from the K-th; slurm: this array task's part)
         [--job-timeout S] (default 900: a job running longer is stopped and reported)
         [--batch-parallel N] (jobs at once, default 1)  [--force] (render existing ones again)
         --job-session FILE.json (one job's session, as --batch gives it: its settings override
         the command line's, the input stays the command line's)
Archive: --pacs AET@HOST:PORT [--aet AET] (ours, default CLEARVIEW) [--timeout S] (default 30:
         the longest wait for the archive; an HTTP answer may take S plus 1 s a 16 KB)
         or --dicomweb URL (a DICOMweb service root, http:// or https://: QIDO-RS to find,
         WADO-RS to retrieve, STOW-RS to store; --timeout as above)
         [--max-instance-mb MB] (default 1024: the largest instance taken)
         [--max-transfer-mb MB] (default 16384: the most one retrieve may bring)
         --find KEY=VALUE (repeatable: PatientID, PatientName with * wildcards, StudyDate
         YYYYMMDD[-YYYYMMDD], AccessionNumber, ModalitiesInStudy, StudyInstanceUID; prints
         {"studies": [...], "limit", "more"} with their series and exits)
         [--limit N] (default 100: the most studies --find lists)
         --study UID [--series UID|N] (N: the Series Number --find gives; retrieve into the
         local study store over C-GET, C-MOVE with --move-port N, or WADO-RS from --dicomweb;
         what the store holds is not fetched again; then open it as --dicom)
         --send (store the --dicom-sc and --export-seg files to the archive; "sent UID" on
         stderr)
         --store DIR (default $CLEARVIEW_STORE, else $XDG_CACHE_HOME/clearview/studies)
         --store-check (every stored file read whole against the index: a JSON report on
         stdout, exit 3 when anything is wrong)
         --store-rebuild (remake the index from the stored files; what cannot be indexed is
         removed and listed in the JSON on stdout)
Reports: --info [--probe-lps X,Y,Z]...  --timing [--frames N] [--hotspot-frames M]
         --measure X,Y ...
Settings (unit, range, default; the same names and ranges as session files):
)" + settingsHelp() +
        "Exit:    " + std::to_string(kExitSuccess) + " success, " + std::to_string(kExitUsage) +
        " bad usage, " + std::to_string(kExitInput) + " bad input or output, " +
        std::to_string(kExitGraphics) + " graphics failure.\n";
    return text;
}

}  // namespace clearview::app
