#!/usr/bin/env bash
# Command-line contract of `reproduce-paper`: the files the issue names, their columns, the
# plots, and errors (exit 2, nothing written).
#   cli_reproduce_paper_test.sh REPRODUCE_PAPER_BINARY SOURCE_DIR
set -u
rp=$1
source "$(dirname "$0")/cli_lib.sh"

"$rp" --out "$tmp/r" >"$tmp/out" 2>"$tmp/err"
check "runs, exit 0" test $? -eq 0
for f in case1.json fig8.csv fig9a.csv fig9b.csv fig8.png fig9a.png fig9b.png case1a.png case1b.png; do
  check "$f written" test -s "$tmp/r/$f"
done
check "fig8.csv columns" test "$(head -1 "$tmp/r/fig8.csv")" = "z,tvmmp_N,tvmmp_S"
check "fig9a.csv columns" test "$(head -1 "$tmp/r/fig9a.csv")" = "mu,tvmmp"
check "fig9b.csv columns" test "$(head -1 "$tmp/r/fig9b.csv")" = "mg,tvmmp"
check "fig9a.csv: mu = 0.1 .. 0.5" test "$(cut -d, -f1 "$tmp/r/fig9a.csv" | tail -n +2 | xargs printf '%.1f ')" = "0.1 0.2 0.3 0.4 0.5 "
check "fig9b.csv: mg = 0 .. 3" test "$(cut -d, -f1 "$tmp/r/fig9b.csv" | tail -n +2 | xargs printf '%.0f ')" = "0 1 2 3 "
check "fig8.csv starts at z = 0.1 and has 20 rows or more" bash -c "test \$(wc -l <'$tmp/r/fig8.csv') -ge 21 && sed -n 2p '$tmp/r/fig8.csv' | grep -q '^0.1000'"
check "PNG files are PNG" test "$(head -c 4 "$tmp/r/fig8.png" | tail -c 3)" = "PNG"
check "case1.json parses, with both cases" python3 -c "import json,sys; d=json.load(open(sys.argv[1])); assert d['case1a']['tvmp']['status'] == 'ok' and d['case1b']['tvmp']['affine_dimension'] >= 1" "$tmp/r/case1.json"
check "no temporary folder left" bash -c "! ls -a '$tmp/r' | grep -q reproduce-paper"

"$rp" >"$tmp/out" 2>"$tmp/err"
check "no --out: exit 2, one line" bash -c "test $? -eq 2 && grep -q -- '--out DIR is required' '$tmp/err' && test \$(wc -l <'$tmp/err') -eq 1"
"$rp" --out "$tmp/x" --hand "$tmp/nothere.yaml" >"$tmp/out" 2>"$tmp/err"
check "missing hand: exit 2, named" bash -c "test $? -eq 2 && grep -q 'nothere.yaml: cannot open the hand file' '$tmp/err'"
check "nothing written on failure" test ! -e "$tmp/x/fig8.csv"

echo x >"$tmp/a_file"
"$rp" --out "$tmp/a_file" >"$tmp/out" 2>"$tmp/err"
check "--out naming a file: exit 2, says it is not a folder" bash -c "test $? -eq 2 && grep -q 'not a folder' '$tmp/err'"
exit $fail
