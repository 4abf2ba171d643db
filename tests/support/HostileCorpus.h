// The corpus of hostile and careless inputs for every reader that is not DICOM (docs/TESTING.md,
// Hostile inputs), made at test time in a scratch folder: meshes whose faces point past their
// vertices, named pipes and devices where files belong, headers naming data files elsewhere,
// decompression bombs, volume files that lie about their size or geometry, and label maps that are
// not label maps. Each input is made with its expected outcome and handed to the Corpus's refused()
// or accepted(): the readers' test (tests/data/HostileReadersTest.cpp) calls the readers there, the
// window's test (tests/app/GuiTest.cpp) opens the same inputs through the window's own open paths.
#pragma once

#include <cstddef>
#include <filesystem>
#include <functional>
#include <string>
#include <type_traits>
#include <vector>

namespace clearview::test::hostile {

// Which reader a refused input is meant for (the window opens each kind its own way).
enum class Reader { Volume, Labels, Mesh, Other };

// A reader called on one input: `run` throws if the input is refused.
struct Call {
    template <typename F>
    requires std::is_invocable_v<F&> Call(F f)
        : run(std::move(f)) {}  // NOLINT(google-explicit-constructor): any other call, kind Other
    Call(Reader r, std::filesystem::path p, std::size_t b, std::function<void()> f)
        : reader(r), path(std::move(p)), budget(b), run(std::move(f)) {}
    Reader reader = Reader::Other;
    std::filesystem::path path;
    std::size_t budget = 0;  // the volume budget asked for; 0 for the default one
    std::function<void()> run;
};

// Counts one group's outcomes and prints them when the group is done.
struct Tally {
    std::string group;
    int refused = 0, accepted = 0, warned = 0;
    ~Tally();
};

class Corpus {
  public:
    virtual ~Corpus() = default;

    // The groups: each makes its inputs in `dir` and hands each to refused() or accepted().
    void meshes();
    void boundedReading();
    void budget();
    void volumeFiles();
    void labelMaps();
    // Made from the shared data (../shared/data), read in place: decompression bombs and headers
    // that claim far more than their data (refused before the image is allocated), Slicer segment
    // fields that disagree with the voxels, files without an orientation, and binary STL files
    // whose header starts with "solid".
    void bombs();
    void segmentFields();
    void orientation();
    void solidBinaryStl();

    std::filesystem::path dir;  // the scratch folder, made and emptied by the caller

  protected:
    // `call` must throw InputError naming the file (its name) and holding every key word.
    virtual void refused(Tally& t, const std::filesystem::path& p, const Call& call,
                         const std::vector<std::string>& words) = 0;
    // `call` reads `p` (and checks what it read); one of its warnings holds `warning`.
    virtual void accepted(Tally& t, const std::filesystem::path& p,
                          const std::function<std::vector<std::string>()>& call,
                          const std::string& warning = "") = 0;

    std::filesystem::path file(const std::string& name, const std::string& bytes);
    std::filesystem::path fifo(const std::string& name);
    std::filesystem::path link(const std::string& name, const std::string& target);
    static Call volume(const std::filesystem::path& p, std::size_t budget = 0);
    static Call labels(const std::filesystem::path& p, std::size_t budget = 0);
    static Call mesh(const std::filesystem::path& p);
};

}  // namespace clearview::test::hostile
