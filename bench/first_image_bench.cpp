// First-image benchmark (docs/TESTING.md, Benchmarks): how long `clearview-render INPUT --out
// x.png` takes beside reading the same study alone (`--info`), phase by phase, on a first start
// (the program cache and Mesa's shader cache both empty) and on a second start of the same plan
// (both warm); and how long the window takes from launch to its first frame on screen (the
// low-resolution preview) and to the full frame. Every figure comes from child processes, as a user
// meets them. Studies: the bundled samples (head, abdomen), the 512x512x141 series of the load
// benchmark and a 512x512x600 CT, both written at benchmark time into the build folder from the
// Philips phantom's slices. Then the first image beside VTK's: the 512x512x141 series as one
// MetaImage file, `clearview-render --volume FILE --out x.png` against vtk-first-image (VTK's
// reader and GPU ray-caster, two isos, one frame in a window), launch to exit, 800x600, both with
// the file in the page cache and the shader caches warm. Prints a phase table and the ratios
// against the targets ("holds" / "MISSED"), writes JSON.
//   clearview-first-image-bench [OUT.json] [BUILD_DIR] [SHARED_DATA]
// The window and VTK are measured only where a display exists (scripts/bench-first-image.sh
// runs this under xvfb-run without one).
#include <sys/wait.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <regex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "BenchSeries.h"
#include "BenchVolume.h"
#include "io/DicomSeries.h"

namespace {

namespace fs = std::filesystem;
using json = nlohmann::ordered_json;
using clearview::bench::median;

constexpr int kRepeats = 3;             // medians of three where a figure is repeated
constexpr double kTargetBesideVtk = 5;  // VTK's launch to picture / ours, same file

std::string quote(const std::string& s) {
    std::string out = "'";
    for (const char c : s)
        out += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return out + "'";
}

struct Run {
    double ms = 0;       // wall clock, launch to exit
    std::string output;  // what the command wrote (stdout and/or stderr, as redirected)
};

// Runs `command` through the shell; throws when it fails. Once more after a pause when the shell
// could not execute the program (126: a build relinking it at that moment).
Run runCommand(const std::string& command, int attempt = 0) {
    const auto t0 = std::chrono::steady_clock::now();
    FILE* p = popen(command.c_str(), "r");
    if (!p)
        throw std::runtime_error("cannot run " + command);
    Run r;
    char buffer[4096];
    for (std::size_t n; (n = std::fread(buffer, 1, sizeof buffer, p)) > 0;)
        r.output.append(buffer, n);
    const int status = pclose(p);
    r.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    if (status != 0 && WIFEXITED(status) && WEXITSTATUS(status) == 126 && attempt < 2) {
        std::this_thread::sleep_for(std::chrono::seconds(5));
        return runCommand(command, attempt + 1);
    }
    if (status != 0)
        throw std::runtime_error("failed (status " + std::to_string(status) + "): " + command +
                                 "\n" + r.output);
    return r;
}

// The caches a run sees: the program-binary cache and Mesa's own shader cache.
struct Caches {
    fs::path programs, mesa;
    void clear() const {
        fs::remove_all(programs);
        fs::remove_all(mesa);
        fs::create_directories(programs);
        fs::create_directories(mesa);
    }
    std::string env() const {
        return "env CLEARVIEW_PROGRAM_CACHE=" + quote(programs.string()) +
               " MESA_SHADER_CACHE_DIR=" + quote(mesa.string()) + " ";
    }
};

struct Study {
    std::string name;
    std::vector<std::string> args;  // the input options
};

struct Start {
    double wallMs = 0;  // `--out x.png` launch to exit (median where repeated)
    json phases;        // --timing's phases_ms of a separate run in the same state
    json programs;      // and its programs: compiled, from_cache
};

struct Result {
    std::string study;
    double readMs = 0;  // `--info` launch to exit, median
    Start cold, second;
};

json timingJson(const std::string& output) {
    const std::size_t open = output.find('{'), close = output.rfind('}');
    if (open == std::string::npos || close == std::string::npos)
        throw std::runtime_error("no --timing report in:\n" + output);
    return json::parse(output.substr(open, close - open + 1));
}

std::string inputArgs(const Study& s) {
    std::string out;
    for (const std::string& a : s.args)
        out += " " + quote(a);
    return out;
}

Result measure(const Study& study, const std::string& exe, const Caches& caches,
               const fs::path& work) {
    Result r;
    r.study = study.name;
    const std::string input = inputArgs(study);
    const std::string png = quote((work / (study.name + ".png")).string());
    const std::string image = caches.env() + quote(exe) + input + " --out " + png + " --force";
    const std::string timing = image + " --timing --frames 1 --hotspot-frames 0";
    std::vector<double> reads;
    for (int i = 0; i < kRepeats; ++i)
        reads.push_back(runCommand(caches.env() + quote(exe) + input + " --info 2>&1").ms);
    r.readMs = median(reads);
    // First start: nothing cached, for the plain run and again for the timed one.
    caches.clear();
    r.cold.wallMs = runCommand(image + " 2>&1").ms;
    caches.clear();
    const json coldReport = timingJson(runCommand(timing + " 2>/dev/null").output);
    r.cold.phases = coldReport["phases_ms"];
    r.cold.programs = coldReport["programs"];
    // Second start of the same plan: everything cached by the runs before.
    std::vector<double> walls;
    for (int i = 0; i < kRepeats; ++i)
        walls.push_back(runCommand(image + " 2>&1").ms);
    r.second.wallMs = median(walls);
    const json secondReport = timingJson(runCommand(timing + " 2>/dev/null").output);
    r.second.phases = secondReport["phases_ms"];
    r.second.programs = secondReport["programs"];
    return r;
}

// The series as one uncompressed MetaImage file, as VTK's reader and clearview-render --volume
// both read it; written once (beside the series, which says when it is whole).
fs::path writeMetaImage(const fs::path& series, const fs::path& file) {
    if (fs::exists(file))
        return file;
    const clearview::Volume v = clearview::io::readDicomSeries(series.string(), "");
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c)
            if (v.grid.direction.m[r][c] != (r == c ? 1.0 : 0.0))
                throw std::runtime_error(series.string() + ": not an axial series; no MetaImage");
    const fs::path partial = file.string() + ".partial";
    {
        std::ofstream out(partial, std::ios::binary);
        out << "ObjectType = Image\nNDims = 3\nBinaryData = True\nBinaryDataByteOrderMSB = False\n"
            << "CompressedData = False\nTransformMatrix = 1 0 0 0 1 0 0 0 1\n"
            << "Offset = " << v.grid.origin.x << " " << v.grid.origin.y << " " << v.grid.origin.z
            << "\nAnatomicalOrientation = RAI\nElementSpacing = " << v.grid.spacing.x << " "
            << v.grid.spacing.y << " " << v.grid.spacing.z << "\nDimSize = " << v.grid.dims[0]
            << " " << v.grid.dims[1] << " " << v.grid.dims[2]
            << "\nElementType = MET_SHORT\nElementDataFile = LOCAL\n";
        out.write(reinterpret_cast<const char*>(v.voxels.data()),
                  std::streamsize(v.voxels.size() * sizeof(int16_t)));
        if (!out)
            throw std::runtime_error("cannot write " + partial.string());
    }
    fs::rename(partial, file);
    return file;
}

struct BesideVtk {
    double oursMs = 0, vtkMs = 0;  // launch to exit, median
};

// The first image of one MetaImage file, ours and VTK's, each started kRepeats times in turn
// after one start of each that fills the page cache and the shader caches.
std::optional<BesideVtk> measureBesideVtk(const std::string& exe, const fs::path& vtk,
                                          const fs::path& file, const Caches& caches,
                                          const fs::path& work) {
    if (!std::getenv("DISPLAY") || !fs::exists(vtk))
        return std::nullopt;
    const std::string ours = caches.env() + quote(exe) + " --volume " + quote(file.string()) +
                             " --size 800x600 --out " + quote((work / "mha.png").string()) +
                             " --force 2>&1";
    const std::string theirs =
        caches.env() + quote(vtk.string()) + " " + quote(file.string()) + " 800 600 2>&1";
    runCommand(ours);
    runCommand(theirs);
    std::vector<double> a, b;
    for (int i = 0; i < kRepeats; ++i) {
        a.push_back(runCommand(ours).ms);
        b.push_back(runCommand(theirs).ms);
    }
    return BesideVtk{median(a), median(b)};
}

struct WindowStart {
    double previewMs = 0, fullMs = 0;  // launch to the frame on screen, median
    std::string previewSize, fullSize;
};

// The window on the head sample: launch to the preview and to the full frame on screen, as it
// reports them (--report-first-frame); --screenshot quits after the full frame.
std::optional<WindowStart> measureWindow(const std::string& gui, const Caches& caches,
                                         const fs::path& work) {
    if (!std::getenv("DISPLAY") || !fs::exists(gui))
        return std::nullopt;
    const std::string command = caches.env() +
                                "XDG_CONFIG_HOME=" + quote((work / "config").string()) + " " +
                                quote(gui) + " --sample head --report-first-frame --screenshot " +
                                quote((work / "window.png").string()) + " 2>&1 >/dev/null";
    static const std::regex first(
        R"(first frame on screen after ([0-9.]+) ms \((preview )?(\S+)\))");
    static const std::regex full(R"(full frame on screen after ([0-9.]+) ms \((\S+)\))");
    std::vector<double> previews, fulls;
    WindowStart w;
    runCommand(command);  // the caches as a second start finds them
    for (int i = 0; i < kRepeats; ++i) {
        const std::string out = runCommand(command).output;
        std::smatch a, b;
        if (!std::regex_search(out, a, first) || !std::regex_search(out, b, full))
            throw std::runtime_error("the window reported no frames:\n" + out);
        previews.push_back(std::stod(a[1].str()));
        fulls.push_back(std::stod(b[1].str()));
        w.previewSize = (a[2].matched ? "preview " : "") + a[3].str();
        w.fullSize = b[2].str();
    }
    w.previewMs = median(previews);
    w.fullMs = median(fulls);
    return w;
}

const char* verdict(bool ok) {
    return ok ? "holds" : "MISSED";
}

double phase(const json& phases, const char* name) {
    return phases.contains(name) ? phases[name].get<double>() : 0.0;
}

}  // namespace

int main(int argc, char** argv) {
    const std::string out = argc > 1 ? argv[1] : "bench-first-image.json";
    const fs::path build = fs::absolute(argc > 2 ? argv[2] : "build/release");
    const std::string shared = argc > 3 ? argv[3] : CLEARVIEW_SHARED_DATA;
    try {
        const std::string exe = (build / "app/clearview-render").string();
        const std::string gui = (build / "app/gui/clearview").string();
        if (!fs::exists(exe))
            throw std::runtime_error(exe + " is not built");
        const fs::path work = build / "bench-first-image";
        fs::create_directories(work);
        const Caches caches{work / "program-cache", work / "mesa-shader-cache"};
        const fs::path series141 = build / "bench-series-512x512x141";
        const fs::path series600 = build / "bench-series-512x512x600";
        clearview::bench::writePhantomSeries(series141, shared, {141});
        clearview::bench::writePhantomSeries(series600, shared, {600});
        const std::vector<Study> studies = {
            {"head", {"--sample", "head"}},
            {"abdomen", {"--sample", "abdomen"}},
            {"512x512x141", {"--dicom", series141.string()}},
            {"512x512x600", {"--dicom", series600.string()}},
        };
        std::vector<Result> results;
        for (const Study& s : studies) {
            std::fprintf(stderr, "first image: %s...\n", s.name.c_str());
            results.push_back(measure(s, exe, caches, work));
        }
        const std::optional<WindowStart> window = measureWindow(gui, caches, work);
        const std::optional<BesideVtk> peer = measureBesideVtk(
            exe, build / "bench/vtk-first-image",
            writeMetaImage(series141, build / "bench-512x512x141.mha"), caches, work);

        // The phase table: each study's first start and second start, ms.
        const char* names[] = {"read",    "fit",         "upload", "brick_maxima",
                               "compile", "first_frame", "encode", "gl_start"};
        std::printf(
            "\nfirst image, phase by phase (ms; --timing of clearview-render --out x.png)\n");
        std::printf("%-12s %-6s %7s %6s %7s %7s %8s %7s %7s %8s %7s | %7s %7s %7s %5s\n", "study",
                    "start", "read", "fit", "upload", "bricks", "compile", "frame", "encode",
                    "gl start", "total", "wall", "info", "ratio", "built");
        json jr = json::array();
        for (const Result& r : results) {
            for (const auto& [label, st] : {std::pair{"first", &r.cold}, {"second", &r.second}}) {
                std::printf("%-12s %-6s", r.study.c_str(), label);
                for (const char* n : names)
                    std::printf(std::string(n) == "gl_start" ? " %8.0f" : " %7.0f",
                                phase(st->phases, n));
                std::printf(" %7.0f | %7.0f %7.0f %7.2f %5d\n", phase(st->phases, "total"),
                            st->wallMs, r.readMs, st->wallMs / r.readMs,
                            st->programs.value("compiled", 0));
            }
            auto start = [&](const Start& st) {
                return json{{"wall_ms", st.wallMs},
                            {"ratio_to_read", st.wallMs / r.readMs},
                            {"phases_ms", st.phases},
                            {"programs", st.programs}};
            };
            jr.push_back({{"study", r.study},
                          {"read_ms", r.readMs},
                          {"first_start", start(r.cold)},
                          {"second_start", start(r.second)}});
        }
        std::printf(
            "(wall: launch to exit of the plain --out run, median of %d on the second "
            "start; info: --info alone, median of %d; ratio = wall / info; built: "
            "programs compiled from source)\n\n",
            kRepeats, kRepeats);

        // First image / read alone is printed, without a target: on small studies llvmpipe's
        // own frame is more than a third of the read (the target against VTK replaces it).
        bool allHold = true;
        for (const Result& r : results) {
            const double cold = r.cold.wallMs / r.readMs, second = r.second.wallMs / r.readMs;
            const int compiled = r.second.programs.value("compiled", -1);
            allHold = allHold && compiled == 0;
            std::printf(
                "%-12s first image / read: first start %.2f, second start %.2f; second start "
                "compiles %d programs in %.0f ms (target 0): %s\n",
                r.study.c_str(), cold, second, compiled, phase(r.second.phases, "compile"),
                verdict(compiled == 0));
        }
        json report{{"studies", jr}};
        if (peer) {
            const double sooner = peer->vtkMs / peer->oursMs;
            const bool ok = sooner >= kTargetBesideVtk;
            allHold = allHold && ok;
            std::printf(
                "first image of the 512x512x141 series from one MetaImage file, 800x600, launch "
                "to exit: ClearView %.0f ms, VTK %.0f ms: %.2fx sooner (target >= %.0f): %s\n",
                peer->oursMs, peer->vtkMs, sooner, kTargetBesideVtk, verdict(ok));
            report["beside_vtk"] = {{"clearview_ms", peer->oursMs},
                                    {"vtk_ms", peer->vtkMs},
                                    {"sooner", sooner},
                                    {"target_sooner", kTargetBesideVtk}};
        } else {
            std::printf(
                "first image beside VTK: not measured (no DISPLAY, or vtk-first-image "
                "not built)\n");
        }
        if (window) {
            const bool ok = window->previewMs < window->fullMs;
            std::printf(
                "window (head sample, Xvfb): launch to first frame on screen %.0f ms (%s), "
                "to the full frame %.0f ms (%s); a low-resolution frame first: %s\n",
                window->previewMs, window->previewSize.c_str(), window->fullMs,
                window->fullSize.c_str(), verdict(ok));
            report["window"] = {{"launch_to_first_frame_ms", window->previewMs},
                                {"first_frame", window->previewSize},
                                {"launch_to_full_frame_ms", window->fullMs},
                                {"full_frame", window->fullSize},
                                {"preview_first", ok}};
        } else {
            std::printf("window: not measured (no DISPLAY, or %s not built)\n", gui.c_str());
        }
        report["all_hold"] = allHold;
        std::ofstream(out) << report.dump(2) << "\n";
        std::printf("wrote %s\n", out.c_str());
        return 0;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "first-image bench: %s\n", e.what());
        return 1;
    }
}
