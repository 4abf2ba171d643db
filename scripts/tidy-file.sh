#!/usr/bin/env bash
# One source file through clang-tidy (.clang-tidy at the top of the tree), as the `tidy` preset's
# CMAKE_CXX_CLANG_TIDY: CMake calls it with the file and, after "--", the compile command.
# Skipped: files generated into the build folder, and the few files that include ITK's headers,
# which stop any compiler but GCC (Debian's ITK 5.2: "#error Unsupported compiler"); GCC builds
# those with -Werror like the rest.
set -euo pipefail
for a in "$@"; do
    [ "$a" = "--" ] && break
    case "$a" in
        */build/*) exit 0 ;;
        *.cpp) if grep -q '^#include <itk' "$a"; then exit 0; fi ;;
    esac
done
exec clang-tidy-14 --quiet --extra-arg=-Wno-unknown-warning-option "$@"
