#!/usr/bin/env bash
# Command-line contract of `tvmmp measure` and `tvmmp polytope`: output formats and exit codes.
#   cli_test.sh TVMMP_BINARY SOURCE_DIR
set -u
tvmmp=$1
src=$2
ex=$src/configs/instances
source "$(dirname "$0")/cli_lib.sh"

"$tvmmp" measure --json "$ex/planar_two_finger.yaml" "$ex/paper_case2_s.yaml" >"$tmp/out" 2>"$tmp/err"
rc=$?
check "valid files exit 0" test $rc -eq 0
check "one JSON line per file" test "$(wc -l <"$tmp/out")" -eq 2
check "JSON keys in order" grep -q '^{"status": "optimal", "tvmmp": [0-9.e-]*, "binding": {"refs": 0, "rvds": [0-9]}, "pairs": \[{"refs": 0, "rvds": 0, "status": "optimal", "alpha": ' "$tmp/out"
check "nothing on stderr" test ! -s "$tmp/err"
check "distribution has one row per RVDS vertex" grep -q '"distribution": \[\[.*\], \[.*\], \[.*\], \[.*\], \[0, 0, 0\]\]' <(head -1 "$tmp/out")

"$tvmmp" >"$tmp/out" 2>"$tmp/err"
rc=$?
check "no command: exit 2, one line on stderr, nothing on stdout" bash -c "test $rc -eq 2 && test ! -s '$tmp/out' && test \$(wc -l <'$tmp/err') -eq 1"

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

# ---- tvmmp polytope
"$tvmmp" polytope --json --obj "$tmp/p.obj" "$ex/planar_two_finger.yaml" >"$tmp/out" 2>"$tmp/err"
check "polytope exits 0" test $? -eq 0
check "polytope JSON keys in order" grep -q '^{"status": "ok", "affine_dimension": 3, "origin": \[.*\], "basis": \[\[1, 0, 0\], \[0, 1, 0\], \[0, 0, 1\]\], "vertices": \[\[.*\], "facets": \[{"normal": \[.*\], "offset": .*}.*\], "volume": [0-9.e-]*, "relative_volume": [0-9.e-]*, "lp_count": [0-9]*, "unbounded_direction": null, "failed_refs": null' "$tmp/out"
check "polytope JSON: tolerance, volume bound and rounding" grep -q '"tolerance": [0-9.e-]*, "volume_error_bound": [0-9.e-]*, "rounding": \[\[.*\]\], "rounding_center": \[.*\], "stats": {.*"rounding_passes": [1-9]' "$tmp/out"
check "polytope nothing on stderr" test ! -s "$tmp/err"
check "--obj writes vertices and faces" bash -c "grep -q '^v ' '$tmp/p.obj' && grep -q '^f ' '$tmp/p.obj'"
check "--obj leaves no temporary file" test -z "$(ls -A "$tmp" | grep part)"

"$tvmmp" polytope "$ex/paper_case2_s.yaml" >"$tmp/out" 2>&1
check "polytope table by default" grep -q "volume (TVMM)" "$tmp/out"

sed 's/  - \[0, -1.0, 0\]/  - [0, -1000.0, 0]/' "$ex/planar_two_finger.yaml" >"$tmp/heavy.yaml"
"$tvmmp" polytope --json "$tmp/heavy.yaml" >"$tmp/out" 2>"$tmp/err"
check "empty polytope is a result (exit 0)" test $? -eq 0
check "empty polytope names the REFS vertex" grep -q '"status": "infeasible".*"failed_refs": 0' "$tmp/out"

"$tvmmp" polytope --json --axes 0,1 --obj "$tmp/q.obj" "$ex/planar_two_finger.yaml" >"$tmp/out" 2>"$tmp/err"
check "bad --axes exits 2" test $? -eq 2
check "bad --axes prints nothing and writes nothing" bash -c "test ! -s '$tmp/out' && test ! -e '$tmp/q.obj' && test \$(wc -l <'$tmp/err') -eq 1"
"$tvmmp" polytope --obj "$tmp/q.xyz" "$ex/planar_two_finger.yaml" >"$tmp/out" 2>"$tmp/err"
check "unknown mesh extension exits 2" bash -c "test $? -eq 2 && grep -q 'unknown mesh extension' '$tmp/err' && test ! -s '$tmp/out'"
"$tvmmp" polytope --tolerance nan "$ex/planar_two_finger.yaml" >"$tmp/out" 2>"$tmp/err"
check "bad --tolerance exits 2" test $? -eq 2
"$tvmmp" polytope --tolerance 1 "$ex/planar_two_finger.yaml" >"$tmp/out" 2>"$tmp/err"
check "--tolerance 1 exits 2 with the range" bash -c "test $? -eq 2 && grep -q \"'1': expected a number in \\[0, 1)\" '$tmp/err'"
"$tvmmp" polytope --json --tolerance 0 "$ex/planar_two_finger.yaml" >"$tmp/out" 2>"$tmp/err"
check "--tolerance 0 (exact) exits 0" bash -c "test $? -eq 0 && grep -q '\"status\": \"ok\"' '$tmp/out'"

# JSON at any size: 75,000 RVDS rows (one LP each) make a measure result of over 10 MB, with a
# contact named in Greek and Japanese; it parses as strict UTF-8 JSON, one line, every pair.
python3 - "$ex/planar_two_finger.yaml" "$tmp/big.yaml" <<'PY'
import math, sys
s = open(sys.argv[1], encoding="utf-8").read()
i = s.index("rvds:")
lines = s[s.index("\n", i) + 1:].split("\n")
k = 0
while k < len(lines) and lines[k].startswith("  - "):
    k += 1
n = 75000
rows = "".join("  - [%.6f, %.6f, %.6f]\n" % (math.cos(2 * math.pi * t / n), math.sin(2 * math.pi * t / n), 0.01 * (t % 7 - 3)) for t in range(n))
text = s[:i] + "rvds:\n" + rows + "\n".join(lines[k:])
open(sys.argv[2], "w", encoding="utf-8").write(text.replace("name: left_tip", "name: \"δάχτυλο 指\"", 1))
PY
"$tvmmp" measure --json "$tmp/big.yaml" >"$tmp/big.json" 2>"$tmp/err"
check "measure --json at over 10 MB: one line of valid UTF-8 JSON with every pair (input names in Greek and Japanese)" python3 -c "
import json, os
raw = open('$tmp/big.json', 'rb').read()
assert len(raw) > 10_000_000, len(raw)
d = json.loads(raw.decode('utf-8', errors='strict'))
assert len(d['pairs']) == 75000 and d['status'] == 'optimal', (len(d['pairs']), d['status'])
assert raw.count(b'\n') == 1 and raw.endswith(b'\n')
"

exit $fail
