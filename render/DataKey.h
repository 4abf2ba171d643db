// The key under which the application gives the renderer the data a layer samples or draws
// (Renderer::setField, setMesh): the CT itself, a segment's smoothed indicator, a mesh, or a mesh
// focus's field (seg::meshIndicator, by which distance importance measures to the mesh).
// Compared and ordered as a value; sessions store the layers' fields, never these keys.
#pragma once

#include <compare>
#include <string>
#include <vector>

namespace clearview::render {

struct DataKey {
    enum class Kind { Ct, Segment, Mesh, MeshField };
    Kind kind = Kind::Ct;
    std::vector<int> segments;  // Segment: the label values that form the surface
    std::string path;           // Mesh, MeshField: the mesh file

    static DataKey ct() { return {}; }
    static DataKey segment(std::vector<int> labels) {
        return {Kind::Segment, std::move(labels), {}};
    }
    static DataKey mesh(std::string file) { return {Kind::Mesh, {}, std::move(file)}; }
    static DataKey meshField(std::string file) { return {Kind::MeshField, {}, std::move(file)}; }

    bool operator==(const DataKey&) const = default;
    // NOLINTNEXTLINE(modernize-use-nullptr): clang-tidy 14 reads the defaulted <=> as a 0 literal
    std::strong_ordering operator<=>(const DataKey&) const = default;

    // "" (the CT), "segment:3+5", "mesh:/path/file.ply", "meshfield:/path/file.ply": for messages.
    std::string text() const;
};

}  // namespace clearview::render
