#!/usr/bin/env bash
# The installed program, outside the source and build trees: `cmake --install` into a temporary
# prefix and the Debian package CPack makes, each unpacked and run from where it landed.
#   install_test.sh BUILD_DIR
# Run as root, and with no clearview package installed already, it also installs the package into
# /usr with dpkg, runs it from there and removes it again.
# Fails (exit 1) naming what is missing or wrong.
set -euo pipefail
build=$(cd "$1" && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"  # nothing below may depend on the source tree being the working folder
fail() { echo "FAIL: $*" >&2; exit 1; }

# The programs find their samples beside themselves (../share/clearview/samples); the notice on
# the head sample's licence file names the folder actually read.
check_tree() {
    local root=$1 what=$2
    for f in bin/clearview bin/clearview-render share/clearview/samples/head/I10 \
             share/clearview/samples/head/LICENSE share/clearview/samples/abdomen/ct.nii.gz \
             share/clearview/samples/abdomen/LICENSE share/applications/clearview.desktop \
             share/icons/hicolor/128x128/apps/clearview.png share/man/man1/clearview-render.1 \
             share/man/man1/clearview.1 share/doc/clearview/LICENSE-sample-head \
             share/doc/clearview/LICENSE; do
        [ -e "$root/$f" ] || fail "$what: $f is not installed"
    done
    if command -v desktop-file-validate >/dev/null; then
        desktop-file-validate "$root/share/applications/clearview.desktop" || fail "$what: desktop entry"
    fi
    # The man page is the program's --help: every option the program lists is in it.
    local page=$root/share/man/man1/clearview-render.1
    head -1 "$page" | grep -q '^\.TH CLEARVIEW-RENDER 1' || fail "$what: $page is no man page"
    for opt in $("$root/bin/clearview-render" --help | grep -o -- '--[a-z][a-z-]*' | sort -u); do
        grep -q -- "$opt" "$page" || fail "$what: the man page lacks $opt"
    done
    env -u CLEARVIEW_SAMPLES "$root/bin/clearview-render" --size 200x150 --out "$work/$what-head.png" \
        2>"$work/$what-head.err" || { cat "$work/$what-head.err" >&2; fail "$what: rendering the head"; }
    grep -q "$root/share/clearview/samples/head" "$work/$what-head.err" \
        || { cat "$work/$what-head.err" >&2; fail "$what: the head sample was not read from $root"; }
    [ "$(head -c 8 "$work/$what-head.png" | od -An -tx1 | tr -d ' ')" = 89504e470d0a1a0a ] \
        || fail "$what: no PNG written"
    env -u CLEARVIEW_SAMPLES "$root/bin/clearview-render" --sample abdomen --info >"$work/$what-abd.json" \
        || fail "$what: --sample abdomen --info"
    grep -q '"labels"' "$work/$what-abd.json" || fail "$what: the abdomen sample has no labels"
    if command -v xvfb-run >/dev/null; then
        env -u CLEARVIEW_SAMPLES XDG_CONFIG_HOME="$work/config" xvfb-run -a -s "-screen 0 1280x900x24" \
            "$root/bin/clearview" --screenshot "$work/$what-window.png" >/dev/null 2>&1 \
            || fail "$what: the window did not show the head sample"
        [ -s "$work/$what-window.png" ] || fail "$what: no window screenshot"
    fi
    echo "$what: installed tree complete, both programs ran from $root"
}

cmake --install "$build" --prefix "$work/prefix/usr" >/dev/null
check_tree "$work/prefix/usr" prefix

cpack --config "$build/CPackConfig.cmake" -B "$work/pkg" >/dev/null \
    || fail "cpack could not make the Debian package"
deb=$(ls "$work"/pkg/clearview_*.deb)
info=$(dpkg-deb -I "$deb")
depends=$(sed -n 's/^ Depends: //p' <<<"$info")
for dep in libqt6widgets6 libqt6opengl6 libepoxy0 libpng16-16 libdcmtk17 libgdcm3.0 \
           libegl-mesa0 libgl1-mesa-dri; do
    grep -q "$dep" <<<"$depends" || fail "the package does not depend on $dep (Depends: $depends)"
done
dpkg-deb -x "$deb" "$work/root"
check_tree "$work/root/usr" package
echo "package: $(basename "$deb"), $(du -k "$deb" | cut -f1) KiB, Depends: $depends"

# For real, into /usr: only as root, and never over a clearview package the machine already has.
if [ "$(id -u)" -eq 0 ] && ! dpkg-query -W -f='${Status}' clearview 2>/dev/null | grep -q " installed"; then
    trap 'dpkg -r clearview >/dev/null 2>&1 || true; rm -rf "$work"' EXIT
    dpkg -i "$deb" >"$work/dpkg.log" 2>&1 \
        || { cat "$work/dpkg.log" >&2; fail "dpkg -i $(basename "$deb") did not install it"; }
    check_tree /usr system
    dpkg -r clearview >"$work/dpkg.log" 2>&1 || { cat "$work/dpkg.log" >&2; fail "dpkg -r clearview"; }
    [ ! -e /usr/bin/clearview-render ] || fail "dpkg -r clearview left /usr/bin/clearview-render"
    echo "system: installed into /usr with dpkg, both programs ran from there, removed again"
else
    echo "system: not installed into /usr (that needs root and no clearview package installed)"
fi
