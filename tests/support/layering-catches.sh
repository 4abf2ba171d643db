#!/usr/bin/env bash
# Layering.CatchesAnUpwardInclude: the layering check (scripts/check-layers.sh) on a copy of the
# sources with one upward include planted into render/Camera.h must fail, naming that line; on the
# copy as it was it must pass.
set -euo pipefail
src=$(cd "$(dirname "$0")/../.." && pwd)
copy=$(mktemp -d)
trap 'rm -rf "$copy"' EXIT
cp -r "$src/core" "$src/io" "$src/segmentation" "$src/render" "$src/app" "$copy/"
bash "$src/scripts/check-layers.sh" "$copy" >/dev/null
echo '#include "app/common/Session.h"' >> "$copy/render/Camera.h"
if out=$(bash "$src/scripts/check-layers.sh" "$copy"); then
    echo "the planted upward include went unnoticed"
    exit 1
fi
echo "$out"
grep -q 'render/Camera.h:[0-9]*: includes "app/common/Session.h": render may not use app/common' <<<"$out"
