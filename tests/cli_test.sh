#!/usr/bin/env bash
# Command-line contract of `tvmmp measure`: output formats and exit codes.
#   cli_test.sh TVMMP_BINARY SOURCE_DIR
set -u
tvmmp=$1
src=$2
ex=$src/configs/instances
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
check() {  # check NAME CONDITION...
  local name=$1; shift
  if "$@"; then echo "ok   $name"; else echo "FAIL $name"; fail=1; fi
}

"$tvmmp" measure --json "$ex/planar_two_finger.yaml" "$ex/paper_case2_s.yaml" >"$tmp/out" 2>"$tmp/err"
rc=$?
check "valid files exit 0" test $rc -eq 0
check "one JSON line per file" test "$(wc -l <"$tmp/out")" -eq 2
check "JSON keys in order" grep -q '^{"status": "optimal", "tvmmp": [0-9.e-]*, "binding": {"refs": 0, "rvds": [0-9]}, "pairs": \[{"refs": 0, "rvds": 0, "status": "optimal", "alpha": ' "$tmp/out"
check "nothing on stderr" test ! -s "$tmp/err"
check "distribution has one row per RVDS vertex" grep -q '"distribution": \[\[.*\], \[.*\], \[.*\], \[.*\], \[0, 0, 0\]\]' <(head -1 "$tmp/out")

"$tvmmp" measure --json --robust "$ex/paper_case2_s.yaml" >"$tmp/out" 2>&1
check "robust pairs carry only rvds" grep -q '"pairs": \[{"rvds": 0, "status"' "$tmp/out"

"$tvmmp" measure "$ex/planar_two_finger.yaml" >"$tmp/out" 2>&1
check "table by default" grep -q "TVMMP" "$tmp/out"

sed 's/normal: \[1.0, 0.0\]/normal: [2.0, 0.0]/' "$ex/planar_two_finger.yaml" >"$tmp/bad.yaml"
"$tvmmp" measure --json "$ex/planar_two_finger.yaml" "$tmp/bad.yaml" >"$tmp/out" 2>"$tmp/err"
rc=$?
check "invalid input exits 2" test $rc -eq 2
check "invalid input prints nothing on stdout" test ! -s "$tmp/out"
check "one line on stderr naming file and field" bash -c "test \$(wc -l <'$tmp/err') -eq 1 && grep -q 'bad.yaml: contacts\[0\] (left_tip).normal' '$tmp/err'"

"$tvmmp" measure "$tmp/missing.yaml" >"$tmp/out" 2>"$tmp/err"
check "missing file exits 2" test $? -eq 2
"$tvmmp" frobnicate >"$tmp/out" 2>"$tmp/err"
check "unknown command exits 2" test $? -eq 2

exit $fail
