#!/usr/bin/env bash
# Command-line contract of `hand-info`: it loads the shipped hands and says what it assumed.
#   cli_hand_info_test.sh HAND_INFO_BINARY SOURCE_DIR
set -u
hi=$1
src=$2
source "$(dirname "$0")/cli_lib.sh"

"$hi" --json "$src/configs/hands/paper_hand.yaml" >"$tmp/out" 2>"$tmp/err"
check "paper hand: exit 0, 16 joints, RE 25 ranges, no notes" bash -c "test $? -eq 0 && python3 -c \"
import json; d = json.load(open('$tmp/out'))
assert len(d['joints']) == 16 and d['notes'] == [] and d['mount'] == 'fixed'
assert all(j['range'] == 'actuator re25_g40 (continuous range)' for j in d['joints'])
assert abs(d['mass'] - 0.612) < 1e-12\""
"$hi" "$src/configs/hands/allegro_right.yaml" >"$tmp/out" 2>"$tmp/err"
check "Allegro: free mount, box ranges noted on stdout and stderr" bash -c "test $? -eq 0 && grep -q 'free mount' '$tmp/out' && test \$(grep -c '^note ' '$tmp/out') -eq 16 && grep -q 'note(s) on what the loader assumed' '$tmp/err'"
"$hi" --q 0,0.5 "$src/configs/hands/paper_hand.yaml" >"$tmp/out" 2>"$tmp/err"
check "wrong --q size: exit 2, one line" bash -c "test $? -eq 2 && test \$(wc -l <'$tmp/err') -eq 1 && test ! -s '$tmp/out'"
"$hi" --q "" "$src/configs/hands/paper_hand.yaml" >"$tmp/out" 2>"$tmp/err"
check "empty --q: exit 2, one line naming it, not the open pose" bash -c "test $? -eq 2 && test \$(wc -l <'$tmp/err') -eq 1 && grep -q \"\-\-q '' is empty\" '$tmp/err' && test ! -s '$tmp/out'"
"$hi" "$tmp/none.urdf" >"$tmp/out" 2>"$tmp/err"
check "missing file: exit 2, named" bash -c "test $? -eq 2 && grep -q 'none.urdf' '$tmp/err'"
"$hi" --json --png "$tmp/coupled.png" "$src/configs/hands/coupled_hand.urdf" >"$tmp/out" 2>"$tmp/err"
check "bare URDF with mimic: inferred tips and palm, coupled joints listed, a PNG" bash -c "test $? -eq 0 && test -s '$tmp/coupled.png' && python3 -c \"
import json; d = json.load(open('$tmp/out'))
assert d['mount'] == 'free' and len(d['joints']) == 6 and len(d['coupled_joints']) == 3, d
assert all(abs(c['multiplier'] - 0.8) < 1e-12 for c in d['coupled_joints'])
assert len(d['fingers']) == 3 and all(abs(f['radius'] - 0.009) < 1e-12 for f in d['fingers'])
assert d['palm']['normal'][2] > 0.99
assert sum('tip on link' in n for n in d['notes']) == 3\""
"$hi" "$src/configs/hands/barrett_hand/bhand_model.urdf" >"$tmp/out" 2>"$tmp/err"
check "URDF with effort 0: exit 2, one line naming the joint and the fix" bash -c "test $? -eq 2 && test \$(wc -l <'$tmp/err') -eq 1 && grep -q 'finger_1_prox_joint' '$tmp/err' && grep -q 'joint_actuators' '$tmp/err' && test ! -s '$tmp/out'"
printf 'format: tvmmp-hand/1\nname: slider\nlinks: [{name: base}, {name: arm, mass: 0.2}]\njoints:\n  - {name: turn, type: revolute, parent: base, child: arm, axis: [0, 1, 0], lower: -2, upper: 2, effort: 2, velocity: 5}\n' >"$tmp/slider.yaml"
"$hi" --json "$tmp/slider.yaml" >"$tmp/out" 2>"$tmp/err"
check "a hand without fingers: exit 0, palm null, the note says it cannot plan" bash -c "test $? -eq 0 && python3 -c \"
import json; d = json.load(open('$tmp/out'))
assert d['fingers'] == [] and d['palm'] is None and any('no fingertips found' in n for n in d['notes']), d\""
exit $fail
