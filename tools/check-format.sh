#!/usr/bin/env bash
# Fails when a C++ source differs from .clang-format (run `tools/check-format.sh --fix` to
# rewrite them in place). Part of the test suite: ctest -L style (tests/CMakeLists.txt).
set -euo pipefail
cd "$(dirname "$0")/.."
cf=$(command -v clang-format-14 || command -v clang-format || true)
if [ -z "$cf" ]; then echo "check-format: clang-format not installed (tools/setup.sh installs it)"; exit 1; fi
mapfile -t files < <(git ls-files '*.cpp' '*.h' '*.hpp' 2>/dev/null || find ingest kernels cache render tools tests -name '*.cpp' -o -name '*.h')
if [ "${1:-}" = "--fix" ]; then "$cf" -i "${files[@]}"; exit 0; fi
# One clang-format process for every file (one per file took a minute here): each drift is a
# "file:line:col: error: code should be clang-formatted" line on stderr.
drift=$("$cf" --dry-run --Werror "${files[@]}" 2>&1 >/dev/null | sed -n 's/^\([^:]*\):[0-9]*:[0-9]*: error:.*clang-format.*/\1/p' | sort -u || true)
if [ -n "$drift" ]; then
  while IFS= read -r f; do echo "format drift: $f"; done <<<"$drift"
  echo "check-format: run tools/check-format.sh --fix"
  exit 1
fi
echo "check-format: ${#files[@]} files clean"
