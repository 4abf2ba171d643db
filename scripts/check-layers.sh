#!/usr/bin/env bash
# The layering rule (docs/ARCHITECTURE.md, "Layers"), checked on every #include of the sources:
# a file may include headers of its own layer, of the layers below it, the C++ and POSIX headers,
# and only the third-party libraries its layer links. Prints each include that breaks the rule
# (file:line: the include, and why) and exits 1 if there is any; CTest runs it as
# Layering.Includes, and Layering.CatchesAnUpwardInclude plants one to see it fail.
#   bash scripts/check-layers.sh [ROOT]     (ROOT: the source tree, default the repository)
set -euo pipefail
root=${1:-$(cd "$(dirname "$0")/.." && pwd)}

# layer: the project layers it may include (besides its own), then the third-party headers it may
# include (a prefix of the path inside <>; "std" stands for the C++ and POSIX headers).
declare -A below=(
    [core]=""
    [segmentation]="core"
    [render]="core"
    [io]="core"
    [app/common]="core io segmentation render"
    [app/cli]="core io segmentation render app/common"
    [app/gui]="core io segmentation render app/common"
)
declare -A third=(
    [core]=""
    [segmentation]=""
    [render]="epoxy/ png.h"
    [io]="dcmtk/ itk gdcm vtk curl/ sqlite3.h nlohmann/ zlib.h"
    [app/common]="nlohmann/ png.h zlib.h ft2build.h libavcodec/ libavformat/ libavutil/ libswscale/"
    [app/cli]="nlohmann/"
    [app/gui]="Q nlohmann/"
)
layers=(core segmentation render io app/common app/cli app/gui)

# The layer a project path belongs to, into $layer ("" for none): the longest layer that prefixes
# it. (It sets a variable rather than printing: a command substitution per include, a subshell
# each, made the check take seconds.)
layerOf() {
    local path=$1 l
    layer=""
    for l in "${layers[@]}"; do
        if [[ $path == "$l/"* && ${#l} -gt ${#layer} ]]; then layer=$l; fi
    done
}

# A third-party header is one with a directory, a capital letter or a library's name at its
# start; the rest (<vector>, <sys/stat.h>, <unistd.h>) is the C++ library and POSIX.
isStandard() {
    local h=$1
    case $h in
        sys/* | *.h) [[ $h =~ ^(sys/[a-z_]+|[a-z_]+)\.h$ ]] && ! isKnownLibrary "$h" ;;
        */*) return 1 ;;
        [A-Z]*) return 1 ;;
        *) return 0 ;;
    esac
}
isKnownLibrary() {
    case $1 in
        png.h | zlib.h | sqlite3.h | ft2build.h | itk* | vtk* | gdcm*) return 0 ;;
        *) return 1 ;;
    esac
}

bad=0
while IFS=: read -r file line text; do
    rel=${file#"$root"/}
    layerOf "$rel"
    own=$layer
    [ -n "$own" ] || continue
    if [[ $text =~ \#include[[:space:]]*\"([^\"]+)\" ]]; then
        inc=${BASH_REMATCH[1]}
        layerOf "$inc"
        target=$layer
        [ -n "$target" ] || continue  # a header beside the file
        [ "$target" = "$own" ] && continue
        if [[ " ${below[$own]} " != *" $target "* ]]; then
            echo "$rel:$line: includes \"$inc\": $own may not use $target (a layer above it or a sibling it does not link)"
            bad=1
        fi
    elif [[ $text =~ \#include[[:space:]]*\<([^\>]+)\> ]]; then
        inc=${BASH_REMATCH[1]}
        isStandard "$inc" && continue
        ok=0
        for p in ${third[$own]}; do
            if [[ $inc == "$p"* ]]; then ok=1; fi
        done
        if [ $ok = 0 ]; then
            echo "$rel:$line: includes <$inc>: $own does not link that library"
            bad=1
        fi
    fi
done < <(grep -rnH --include='*.h' --include='*.cpp' '^[[:space:]]*#[[:space:]]*include' \
    "$root/core" "$root/io" "$root/segmentation" "$root/render" "$root/app" 2>/dev/null || true)

if [ $bad = 0 ]; then
    echo "layers hold: every include is of its own layer, a layer below or a library it links"
fi
exit $bad
