#!/usr/bin/env bash
# A raw scan's density through plan-grasp: a closed UV sphere of 1,317,064 triangles (r = 5 cm,
# 56 MB of OBJ), generated here. It must plan (status ok) on a clustered collision copy that the
# notes describe, and stay under 2 GB resident; mesh-info must show the copy. The time is
# printed, not asserted (geometry/README.md, "Dense scans").
#   cli_dense_scan_test.sh APPS_DIR
set -u
apps=$(cd "$1" && pwd)
source "$(dirname "$0")/cli_lib.sh"
python3 - "$tmp/sphere.obj" <<'PY'
import math, sys
nlat, nlon, r = 407, 1622, 0.05
idx = lambda i, j: 2 + (i - 1) * nlon + (j % nlon)
with open(sys.argv[1], "w") as f:
    f.write("v 0 0 %g\n" % r)
    for i in range(1, nlat):
        t = math.pi * i / nlat
        f.write("".join("v %.9f %.9f %.9f\n" % (r * math.sin(t) * math.cos(2 * math.pi * j / nlon), r * math.sin(t) * math.sin(2 * math.pi * j / nlon),
                                                  r * math.cos(t)) for j in range(nlon)))
    f.write("v 0 0 %g\n" % -r)
    f.write("".join("f 1 %d %d\n" % (idx(1, j), idx(1, j + 1)) for j in range(nlon)))
    for i in range(1, nlat - 1):
        f.write("".join("f %d %d %d\nf %d %d %d\n" % (idx(i, j), idx(i + 1, j), idx(i + 1, j + 1), idx(i, j), idx(i + 1, j + 1), idx(i, j + 1))
                        for j in range(nlon)))
    south = nlon * (nlat - 1) + 2
    f.write("".join("f %d %d %d\n" % (south, idx(nlat - 1, j + 1), idx(nlat - 1, j)) for j in range(nlon)))
PY
"$apps/mesh-info" --json "$tmp/sphere.obj" >"$tmp/info.json" 2>"$tmp/err"
check "mesh-info: 1,317,064 triangles, a collision copy within 0.05 mm" python3 -c "
import json; d = json.load(open('$tmp/info.json'))
assert d['triangles'] == 1317064, d
assert 10000 < d['collision_triangles'] <= 100000 and 0 < d['collision_deviation'] <= 0.05e-3, d"
python3 - "$apps/plan-grasp" "$tmp" <<'PY' >"$tmp/run.txt" 2>&1
import json, resource, subprocess, sys, time
exe, d = sys.argv[1], sys.argv[2]
start = time.monotonic()
p = subprocess.run([exe, "--object", d + "/sphere.obj", "--out", d + "/out.json"], capture_output=True, text=True)
wall = time.monotonic() - start
rss = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss * 1024
print("exit %d, %.1f s, %.0f MB resident; %s" % (p.returncode, wall, rss / 1e6, p.stderr.strip()[:300]))
r = json.load(open(d + "/out.json"))
print("status %s, tvmmp %s, min_tvmmp %s" % (r["status"], r.get("tvmmp"), r.get("min_tvmmp")))
assert p.returncode == 0 and r["status"] == "ok" and r["min_tvmmp"] > 0.9, r.get("reason")
assert any("collision queries use a copy of" in n for n in r["notes"]), r["notes"]
assert rss < 2e9, rss
PY
rc=$?
cat "$tmp/run.txt"
check "plan-grasp: the dense sphere plans on the copy, under 2 GB" test $rc -eq 0
exit $fail
