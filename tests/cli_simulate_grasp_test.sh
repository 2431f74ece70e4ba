#!/usr/bin/env bash
# Command-line contract of `simulate-grasp` and `plan-grasp --simulate`: a planned result replays
# in MuJoCo and passes, the report as text and JSON, the PNG and the MJCF model; one-line errors
# with exit 2 and nothing written.
#   cli_simulate_grasp_test.sh PLAN_GRASP_BINARY SIMULATE_GRASP_BINARY SOURCE_DIR
set -u
pg=$1
sg=$2
src=$3
source "$(dirname "$0")/cli_lib.sh"
small=(--max-candidates 300 --refine-evaluations 10)

"$pg" "${small[@]}" --out "$tmp/r.json" 2>"$tmp/err"
"$sg" "$tmp/r.json" >"$tmp/out" 2>"$tmp/err"
check "the ball lift replays: exit 0, PASSED and the phases" bash -c "test $? -eq 0 && head -1 '$tmp/out' | grep -q '^PASSED' && grep -q 'hold' '$tmp/out' && grep -q 'task' '$tmp/out'"
"$sg" "$tmp/r.json" --json --png "$tmp/s.png" --mjcf "$tmp/m.xml" >"$tmp/out" 2>"$tmp/err"
check "--json: one object with the documented fields" python3 -c "
import json; d = json.loads(open('$tmp/out').read())
for k in ['passed', 'reason', 'phases', 'tracking_error', 'max_penetration', 'fingers_in_contact', 'other_links_in_contact',
          'contact_model_error', 'object_convex', 'simulated_seconds', 'wall_seconds', 'notes']:
    assert k in d, k
assert d['passed'] and d['reason'] is None and [p['name'] for p in d['phases']] == ['grasp', 'hold', 'task'], d
assert d['tracking_error'] < 0.01 and sorted(d['fingers_in_contact']) == ['f1', 'f2', 'f3', 'f4'], d
"
check "--png: a PNG image; --mjcf: the MuJoCo model" python3 -c "
b = open('$tmp/s.png', 'rb').read(); assert b[:8] == b'\x89PNG\r\n\x1a\n' and len(b) > 5000
x = open('$tmp/m.xml').read(); assert x.startswith('<mujoco') and 'joint:f1_j1' in x and 'motor:f4_j4' in x
"
"$sg" "$tmp/r.json" --controller position --timestep 0.0005 --json >"$tmp/out" 2>"$tmp/err"
check "the position controller and another time step also run" bash -c "test $? -eq 0 && grep -q '\"phases\"' '$tmp/out'"
"$sg" "$tmp/r.json" --controller position --servo-scale 0.5 --json >"$tmp/out" 2>"$tmp/err"
check "the position servo, half as stiff, executes the plan's targets from the pre-grasp and passes" python3 -c "
import json; d = json.loads(open('$tmp/out').read())
assert d['passed'] and [p['name'] for p in d['phases']] == ['approach', 'grasp', 'hold', 'task'], d
"
# A result from before the squeeze targets: the simulation computes them and says so.
python3 -c "
import json; d = json.load(open('$tmp/r.json'))
for k in ['squeeze', 'servo_stiffness', 'pregrasp', 'grasp']: del d[k]
for w in d['trajectory']: del w['squeeze_joint_angles']
json.dump(d, open('$tmp/old.json', 'w'))"
"$sg" "$tmp/old.json" --controller position --json >"$tmp/out" 2>"$tmp/err"
check "a result without squeeze targets: computed, with a note" python3 -c "
import json; d = json.loads(open('$tmp/out').read())
assert any('no squeeze targets' in n for n in d['notes']), d['notes']
"
# The same result pretty-printed with tabs (valid JSON; YAML would refuse tab indentation).
python3 -c "import json; json.dump(json.load(open('$tmp/r.json')), open('$tmp/tabs.json', 'w'), indent='\t')"
"$sg" "$tmp/tabs.json" --json >"$tmp/out" 2>"$tmp/err"
check "a result indented with tabs replays" bash -c "test $? -eq 0 && grep -q '\"phases\"' '$tmp/out'"

# plan-grasp --simulate: the returned grasp passed, the report and every grasp tried in the JSON.
"$pg" "${small[@]}" --simulate 2 --out "$tmp/s.json" 2>"$tmp/err"
check "--simulate 2: the returned grasp passed in MuJoCo" python3 -c "
import json; d = json.load(open('$tmp/s.json'))
assert d['status'] == 'ok' and d['simulation']['passed'], d.get('simulation')
assert 1 <= len(d['simulated']) <= 3 and any(s['passed'] for s in d['simulated']) and 'verification' in d['timings']['stages']
"

# Errors: one line on stderr naming the culprit, exit 2, nothing written.
nothing() { test ! -e "$tmp/e.png" && test ! -s "$tmp/out" && test "$(wc -l <"$tmp/err")" -eq 1; }
"$sg" "$tmp/none.json" --png "$tmp/e.png" >"$tmp/out" 2>"$tmp/err"
check "missing result: exit 2, one line naming it, nothing written" bash -c "test $? -eq 2 && grep -q 'none.json' '$tmp/err'" && check "  ... and nothing written" nothing
printf 'format: tvmmp-task/1\nname: far\nobject: {xy: [0.3, 0], yaw: 0}\nrefs: {weight: true}\nrvds: [[0, 0, 1, 0, 0, 0]]\n' >"$tmp/far.yaml"
python3 -c "
import json; d = json.load(open('$tmp/r.json')); d['status'] = 'no_grasp'; d['reason'] = 'none of 3 candidates was valid'
json.dump(d, open('$tmp/n.json', 'w'))"
"$sg" "$tmp/n.json" --png "$tmp/e.png" >"$tmp/out" 2>"$tmp/err"
check "a result without a grasp: exit 2, one line saying so" bash -c "test $? -eq 2 && grep -q 'no grasp to simulate' '$tmp/err'" && check "  ... and nothing written" nothing
python3 -c "
import json; d = json.load(open('$tmp/r.json')); del d['joint_angles']['f2_j3']
json.dump(d, open('$tmp/j.json', 'w'))"
"$sg" "$tmp/j.json" --png "$tmp/e.png" >"$tmp/out" 2>"$tmp/err"
check "a result missing a joint: exit 2, one line naming it" bash -c "test $? -eq 2 && grep -q 'f2_j3' '$tmp/err'" && check "  ... and nothing written" nothing
"$sg" "$tmp/r.json" --controller magic --png "$tmp/e.png" >"$tmp/out" 2>"$tmp/err"
check "unknown controller: exit 2, one line" bash -c "test $? -eq 2 && grep -q 'magic' '$tmp/err'" && check "  ... and nothing written" nothing
python3 -c "
import json; d = json.load(open('$tmp/r.json')); d['servo_stiffness']['f1_j2'] = -3
json.dump(d, open('$tmp/k.json', 'w'))"
"$sg" "$tmp/k.json" --controller position --png "$tmp/e.png" >"$tmp/out" 2>"$tmp/err"
check "a negative servo stiffness: exit 2, one line naming the joint" bash -c "test $? -eq 2 && grep -q 'servo_stiffness.f1_j2' '$tmp/err'" && check "  ... and nothing written" nothing
"$sg" "$tmp/r.json" --servo-scale 0 --png "$tmp/e.png" >"$tmp/out" 2>"$tmp/err"
check "--servo-scale 0: exit 2, one line" bash -c "test $? -eq 2 && grep -q 'servo-scale' '$tmp/err'" && check "  ... and nothing written" nothing
"$sg" "$tmp/r.json" --timestep 0 --png "$tmp/e.png" >"$tmp/out" 2>"$tmp/err"
check "zero time step: exit 2, one line" bash -c "test $? -eq 2 && grep -q 'timestep' '$tmp/err'" && check "  ... and nothing written" nothing
exit $fail
