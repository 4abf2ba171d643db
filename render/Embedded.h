// Files embedded in the binary at build time (cmake/EmbedFiles.cmake), under their source paths
// relative to shaders/ or resources/.
#pragma once

#include <cstddef>
#include <string_view>

namespace clearview::embedded {

struct File {
    const char* path;
    const unsigned char* data;
    std::size_t size;
    std::string_view text() const { return {reinterpret_cast<const char*>(data), size}; }
};

struct Table {
    const File* files;
    std::size_t count;
    const File* find(std::string_view path) const {
        for (std::size_t i = 0; i < count; ++i)
            if (path == files[i].path)
                return &files[i];
        return nullptr;
    }
};

const Table& shaders();    // shaders/**.{vert,frag,comp,glsl}
const Table& resources();  // resources/luts/*.png and other small resources

}  // namespace clearview::embedded
