#!/usr/bin/env bash
# Set-up on a fresh Debian 12 machine, in one command each (see README.md):
#   bash scripts/clearview.sh demo   install what is missing, build, open the bundled head CT
#                                    (the window with a display, else a ClearView PNG)
#   bash scripts/clearview.sh test   install what is missing, check the C++ layout
#                                    (scripts/format.sh --check), build, run the whole test suite,
#                                    then the sanitizer and tidy checks (scripts/ci-checks.sh)
# With CI=true the build treats warnings as errors.
set -euo pipefail
cd "$(dirname "$0")/.."

PACKAGES=(cmake ninja-build g++ pkg-config
          libcurl4-openssl-dev
          qt6-base-dev libqt6opengl6-dev libvtk9-dev libinsighttoolkit5-dev libgdcm-dev libdcmtk-dev
          libepoxy-dev libegl-dev libgl-dev libegl-mesa0 libgl1-mesa-dri libglx-mesa0 libpng-dev
          zlib1g-dev nlohmann-json3-dev libgtest-dev
          xvfb xauth imagemagick dicom3tools clang-format-14 clang-tidy-14 dpkg-dev
          libsqlite3-dev orthanc orthanc-dicomweb slurm-wlm munge jq procps iproute2
          libfreetype-dev fonts-dejavu-core libavcodec-dev libavformat-dev libswscale-dev
          libavutil-dev)

install_missing() {
    local missing=()
    for p in "${PACKAGES[@]}"; do
        dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
    done
    [ ${#missing[@]} -eq 0 ] && return 0
    echo "installing: ${missing[*]}"
    local sudo=""
    [ "$(id -u)" -eq 0 ] || sudo="sudo"
    $sudo apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
}

# build PRESET [TARGET...]: the whole tree, or only the targets named (the demo builds the two
# programs it runs, not the test suite).
build() {
    local preset=$1
    shift
    cmake --preset "$preset" >/dev/null
    cmake --build --preset "$preset" -j "$(nproc)" ${1:+--target "$@"}
}

preset=release
[ "${CI:-}" = "true" ] && preset=ci

case "${1:-}" in
    demo)
        install_missing
        build "$preset" clearview clearview-render
        bin="build/$preset/app"
        if [ -n "${DISPLAY:-}${WAYLAND_DISPLAY:-}" ]; then
            exec "$bin/gui/clearview"
        fi
        out="$PWD/build/$preset/clearview-head.png"
        "$bin/clearview-render" --out "$out" --force
        echo "no display: wrote the ClearView image of the bundled head CT to $out"
        ;;
    test)
        install_missing
        bash scripts/format.sh --check
        build "$preset"
        ctest --preset "$preset"
        bash scripts/ci-checks.sh
        ;;
    *)
        echo "usage: bash scripts/clearview.sh demo|test" >&2
        exit 2
        ;;
esac
