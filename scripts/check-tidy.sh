#!/usr/bin/env bash
# Runs the checks of .clang-tidy (clang-tidy 14, Debian's clang-tidy package) over every C++
# source of the build; exits 1 on any finding. About 8 minutes on 2 cores, so not part of CI.
#   scripts/check-tidy.sh [BUILD_DIR]   (default /tmp/tvmmp-tidy; configured here if needed)
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-/tmp/tvmmp-tidy}
command -v run-clang-tidy > /dev/null || { echo "check-tidy: run-clang-tidy is not installed (apt-get install clang-tidy)"; exit 1; }
[ -f "$build/compile_commands.json" ] || cmake -S . -B "$build" -DCMAKE_EXPORT_COMPILE_COMMANDS=ON > /dev/null
log=$(mktemp)
if run-clang-tidy -p "$build" -j "$(nproc)" -quiet 'metric/|geometry/|planner/|apps/|tests/' > "$log" 2>&1 &&
   ! grep -qE '(warning|error): ' "$log"; then
  echo "check-tidy: no findings"
  rm -f "$log"
else
  grep -E '(warning|error): ' "$log" | sort -u
  echo "check-tidy: findings above (full log: $log)"
  exit 1
fi
