#!/usr/bin/env bash
# The C++ sources in .clang-format's layout.
#   bash scripts/format.sh          rewrite every tracked .cpp/.h file in place
#   bash scripts/format.sh --check  change nothing; list the files that differ and fail if any do
# (the README's test command, and so CI, runs the check)
set -euo pipefail
cd "$(dirname "$0")/.."
mapfile -t files < <(git ls-files '*.cpp' '*.h')
if [ "${1:-}" = "--check" ]; then
    bad=()
    for f in "${files[@]}"; do
        clang-format-14 --dry-run --Werror "$f" >/dev/null 2>&1 || bad+=("$f")
    done
    if [ ${#bad[@]} -gt 0 ]; then
        printf 'not in .clang-format layout (bash scripts/format.sh rewrites them):\n' >&2
        printf '  %s\n' "${bad[@]}" >&2
        exit 1
    fi
    echo "format: ${#files[@]} files in .clang-format layout"
else
    clang-format-14 -i "${files[@]}"
fi
