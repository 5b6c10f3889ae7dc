#!/usr/bin/env bash
# Fails when a C++ source differs from .clang-format (run `tools/check-format.sh --fix` to
# rewrite them in place). Part of the test suite: ctest -L style (tests/CMakeLists.txt).
set -euo pipefail
cd "$(dirname "$0")/.."
cf=$(command -v clang-format-14 || command -v clang-format || true)
if [ -z "$cf" ]; then echo "check-format: clang-format not installed (tools/setup.sh installs it)"; exit 1; fi
mapfile -t files < <(git ls-files '*.cpp' '*.h' '*.hpp' 2>/dev/null || find ingest kernels cache render tools tests -name '*.cpp' -o -name '*.h')
if [ "${1:-}" = "--fix" ]; then "$cf" -i "${files[@]}"; exit 0; fi
bad=0
for f in "${files[@]}"; do
  if ! "$cf" --dry-run --Werror "$f" >/dev/null 2>&1; then echo "format drift: $f"; bad=1; fi
done
[ $bad -eq 0 ] && echo "check-format: ${#files[@]} files clean"
exit $bad
