#!/usr/bin/env bash
# The sources are formatted by .clang-format (clang-format 14, Debian 12's): lists every file
# whose formatting differs and exits 1 if any does. Fix with:
#   git ls-files '*.cpp' '*.h' | xargs clang-format -i
set -euo pipefail
cd "$(dirname "$0")/.."
command -v clang-format > /dev/null || { echo "check-format: clang-format is not installed (apt-get install clang-format)"; exit 1; }
bad=0
while IFS= read -r f; do
  if ! clang-format --dry-run --Werror "$f" > /dev/null 2>&1; then
    echo "check-format: $f differs from .clang-format's output"
    bad=1
  fi
done < <(git ls-files '*.cpp' '*.h')
[ "$bad" = 0 ] && echo "check-format: every C++ source is formatted"
exit "$bad"
