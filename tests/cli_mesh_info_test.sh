#!/usr/bin/env bash
# Command-line contract of `mesh-info`: output formats and exit codes.
#   cli_mesh_info_test.sh MESH_INFO_BINARY SOURCE_DIR
set -u
mi=$1
src=$2
source "$(dirname "$0")/cli_lib.sh"

"$mi" --json "$src/meshes/box.obj" >"$tmp/out" 2>"$tmp/err"
check "valid mesh exits 0" test $? -eq 0
check "JSON keys in order" grep -q '^{"vertices": 8, "triangles": 12, "degenerate_dropped": 0, "area": [0-9.e-]*, "closed": true, "volume": [0-9.e-]*, "center_of_mass": \[.*\], "bbox_min": \[.*\], "bbox_max": \[.*\]' "$tmp/out"
check "nothing on stderr" test ! -s "$tmp/err"
check "the box's 12 sharp edges, judged over the 3 mm patch" grep -q '"sharp_edges": 12, "near_sharp_edge_area_fraction": 0.2[0-9]*, "sharp_edge_margin": 0.004[0-9]*, "contact_patch_radius": 0.003[0-9]*, "collision_triangles": 12, "collision_deviation": 0}' "$tmp/out"
"$mi" --json --sharp-edge-margin 0 "$src/meshes/box.obj" >"$tmp/out" 2>&1
check "margin 0: no area near an edge" grep -q '"near_sharp_edge_area_fraction": 0,' "$tmp/out"
"$mi" --contact-patch -1 "$src/meshes/box.obj" >"$tmp/out" 2>"$tmp/err"
check "negative --contact-patch exits 2" bash -c "test $? -eq 2 && grep -q -- '--contact-patch' '$tmp/err'"

head -n -2 "$src/meshes/box.obj" >"$tmp/open.obj"
"$mi" --json "$tmp/open.obj" >"$tmp/out" 2>&1
check "open mesh: closed false, volume and centre of mass null" grep -q '"closed": false, "volume": null, "center_of_mass": null' "$tmp/out"
check "open mesh: no sharp edges judged" grep -q '"sharp_edges": null, "near_sharp_edge_area_fraction": null' "$tmp/out"

"$mi" "$src/meshes/ball.obj" >"$tmp/out" 2>&1
check "table by default" grep -q "closed              yes" "$tmp/out"

sed 's/^v \(.*\)/v \1/' "$src/meshes/box.obj" | awk '/^v /{printf "v %.9f %.9f %.9f\n", $2*1000, $3*1000, $4*1000; next} {print}' >"$tmp/box_mm.obj"
"$mi" --json "$tmp/box_mm.obj" >"$tmp/out" 2>"$tmp/err"
check "millimetre file without --scale exits 2 with a hint" bash -c "test $? -eq 2 && grep -q -- '--scale 0.001' '$tmp/err' && test ! -s '$tmp/out' && test \$(wc -l <'$tmp/err') -eq 1"
"$mi" --json --scale 0.001 "$tmp/box_mm.obj" >"$tmp/out" 2>&1
check "--scale 0.001 gives the metre volume" grep -q '"volume": 0.000239999' "$tmp/out"

"$mi" "$tmp/missing.obj" >"$tmp/out" 2>"$tmp/err"
check "missing file exits 2" bash -c "test $? -eq 2 && grep -q 'missing.obj' '$tmp/err'"
"$mi" --up x "$src/meshes/box.obj" >"$tmp/out" 2>"$tmp/err"
check "bad --up exits 2" test $? -eq 2

exit $fail
