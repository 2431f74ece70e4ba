#!/usr/bin/env bash
# Command-line contract of `plan-grasp`: the JSON result, the exported instance that `tvmmp
# measure` re-evaluates to the reported TVMMP, the same result for the same seed, and one-line
# errors with exit 2 and nothing written.
#   cli_plan_grasp_test.sh PLAN_GRASP_BINARY TVMMP_BINARY SOURCE_DIR
set -u
pg=$1
tv=$2
src=$3
source "$(dirname "$0")/cli_lib.sh"
small=(--max-candidates 300 --refine-evaluations 10)

"$pg" "${small[@]}" --out "$tmp/r.json" --export-instance "$tmp/g.yaml" >"$tmp/out" 2>"$tmp/err"
check "ball lift: exit 0, JSON only in --out" bash -c "test $? -eq 0 && test ! -s '$tmp/out' && test -s '$tmp/r.json' && test -s '$tmp/g.yaml'"
check "ball lift: the documented fields" python3 -c "
import json; d = json.load(open('$tmp/r.json'))
for k in ['status', 'seed', 'hand', 'object', 'task', 'tvmmp', 'min_tvmmp', 'profile', 'joint_angles', 'contacts',
          'approach_path', 'candidates', 'refinement', 'timings', 'trajectory', 'friction', 'friction_safety', 'friction_margin',
          'task_file', 'hand_file', 'object_file', 'object_scale', 'ranked_by', 'fingertips', 'pregrasp', 'grasp', 'squeeze',
          'servo_stiffness']:
    assert k in d, k
# What a position-controlled hand executes: pre-grasp (the approach's start), grasp, squeeze
# targets for servos of the stated stiffness, and every waypoint's own squeeze targets.
names = list(d['joint_angles'])
assert d['grasp']['joint_angles'] == d['joint_angles'] and 'wrist_pose' not in d['grasp'], d['grasp']
assert list(d['squeeze']['joint_angles']) == names and d['squeeze']['joint_angles'] != d['joint_angles']
assert [d['pregrasp']['joint_angles'][n] for n in names] == d['approach_path'][0]
assert list(d['servo_stiffness']) == names and all(abs(k - 10.52) < 1e-9 for k in d['servo_stiffness'].values())
assert all(list(w['squeeze_joint_angles']) == names for w in d['trajectory'])
assert all(len(c['holding_force']) == 3 for c in d['contacts'])
import os
assert d['ranked_by'] == 'min_tvmmp' and d['min_tvmmp'] > 0, d['ranked_by']
# The files as absolute paths (the result reads from any folder), the fingertip spheres used.
assert all(os.path.isabs(d[k]) and os.path.isfile(d[k]) for k in ['hand_file', 'object_file', 'task_file']), d['hand_file']
assert [t['finger'] for t in d['fingertips']] == ['f1', 'f2', 'f3', 'f4'] and all(t['radius'] == 0.005 for t in d['fingertips'])
assert d['fingertips'][0]['link'] == 'f1_link3' and d['fingertips'][0]['centre'] == [0.1, 0, 0]
# The trajectory the planner followed: every waypoint's object and wrist pose, joints, TVMMP.
t = d['trajectory']
assert len(t) == 11 and [w['s'] for w in t] == [p['s'] for p in d['profile']]
assert [w['tvmmp'] for w in t] == [p['tvmmp'] for p in d['profile']]
assert all(len(w['joint_angles']) == 16 for w in t) and t[0]['joint_angles'] == d['joint_angles']
assert abs(t[-1]['object_pose']['position'][2] - t[0]['object_pose']['position'][2] - 0.05) < 1e-12
# The friction it needs, within what it has (planned with mu / k, k = 1.5 by default).
m = d['friction_margin']
assert d['friction_safety'] == 1.5 and m['available_mu'] == d['friction'] == 0.3
assert 0 <= m['required_mu'] <= d['friction'] / d['friction_safety'] + 1e-4, m
assert d['status'] == 'ok' and d['seed'] == 1 and d['hand'] == 'paper_hand' and d['object'] == 'ball' and d['task'] == 'lift', d
assert len(d['joint_angles']) == 16 and len(d['profile']) == 11
assert d['min_tvmmp'] == min(p['tvmmp'] for p in d['profile'])
assert d['refinement']['after'] >= d['refinement']['before']
fingers = [c for c in d['contacts'] if c['finger'] is not None]
assert len(fingers) == 4 and all(c['state'] == 'F' for c in fingers)
assert d['candidates']['sampled'] == 300 and d['candidates']['stopped_by'] == 'max_candidates'
assert len(d['approach_path']) >= 2 and all(len(q) == 16 for q in d['approach_path'])
"
"$tv" measure --json "$tmp/g.yaml" >"$tmp/m.json" 2>"$tmp/err"
check "the exported instance re-evaluates to the reported TVMMP" python3 -c "
import json; d = json.load(open('$tmp/r.json')); m = json.loads(open('$tmp/m.json').readline())
assert m['status'] == 'optimal' and abs(m['tvmmp'] - d['tvmmp']) <= 1e-9 * max(1.0, d['tvmmp']), (m['tvmmp'], d['tvmmp'])
"
"$pg" "${small[@]}" --out "$tmp/r2.json" 2>"$tmp/err"
check "same seed, same result (timings aside)" python3 -c "
import json; a = json.load(open('$tmp/r.json')); b = json.load(open('$tmp/r2.json'))
a.pop('timings'); b.pop('timings')
assert a == b
"
"$pg" "${small[@]}" --num-grasps 3 --out "$tmp/k.json" 2>"$tmp/err"
check "--num-grasps 3: the same best grasp, then distinct alternatives with approaches, ranked" python3 -c "
import json; a = json.load(open('$tmp/r.json')); k = json.load(open('$tmp/k.json'))
assert a['alternatives'] == [] and k['joint_angles'] == a['joint_angles'] and k['min_tvmmp'] == a['min_tvmmp']
alts = k['alternatives']
assert 1 <= len(alts) <= 2, len(alts)
grasps = [k] + alts
def fingers(g): return [c['position'] for c in g['contacts'] if c['finger'] is not None]
for i in range(len(grasps)):
    for j in range(i):
        d = max(sum((x - y) ** 2 for x, y in zip(p, q)) ** 0.5 for p, q in zip(fingers(grasps[i]), fingers(grasps[j])))
        assert d > 0.01 - 1e-9, (i, j, d)
mins = [g['min_tvmmp'] for g in alts]
assert mins == sorted(mins, reverse=True)
for g in alts:
    assert g['min_tvmmp'] == min(p['tvmmp'] for p in g['profile']) and len(g['approach_path']) >= 2 and len(g['joint_angles']) == 16
"
"$pg" "${small[@]}" --seed 2 --out "$tmp/r3.json" 2>"$tmp/err"
check "--seed 2: printed, another grasp" python3 -c "
import json; a = json.load(open('$tmp/r.json')); b = json.load(open('$tmp/r3.json'))
assert b['seed'] == 2 and a['joint_angles'] != b['joint_angles']
"

# The scene: one named node per link with collision shapes, the object, the table, the contact
# markers; glTF binary and OBJ through assimp; PNG renderings of it and of the profile.
"$pg" "${small[@]}" --out "$tmp/s.json" --scene "$tmp/s.glb" --scene-png "$tmp/s.png" --profile-png "$tmp/p.png" 2>"$tmp/err"
check "scene: exit 0, GLB and PNGs written" bash -c "test $? -eq 0 && test -s '$tmp/s.glb' && test -s '$tmp/s.png' && test -s '$tmp/p.png'"
check "scene: the GLB's nodes are the 12 links, object, table and 5 contacts with normals" python3 -c "
import json, struct
b = open('$tmp/s.glb', 'rb').read()
assert b[:4] == b'glTF'
n, kind = struct.unpack('<I4s', b[12:20]); assert kind == b'JSON'
names = sorted(x.get('name', '') for x in json.loads(b[20:20 + n])['nodes'])
links = sorted('f%d_link%d' % (f, l) for f in range(1, 5) for l in range(1, 4))
want = links + ['object', 'table'] + ['contact_f%d' % f for f in range(1, 5)] + ['normal_f%d' % f for f in range(1, 5)] + ['contact_table_0', 'normal_table_0']
assert all(w in names for w in want), (want, names)
"
check "scene: the PNGs are PNG images" python3 -c "
for f in ['$tmp/s.png', '$tmp/p.png']:
    b = open(f, 'rb').read(); assert b[:8] == b'\x89PNG\r\n\x1a\n' and len(b) > 5000, f
"
"$pg" "${small[@]}" --scene "$tmp/s.obj" >/dev/null 2>"$tmp/err"
check "scene: OBJ with a group per node" python3 -c "
import json
groups = [l.split()[1] for l in open('$tmp/s.obj') if l.startswith('g ')]
assert 'object' in groups and 'table' in groups and 'f1_link3' in groups, groups
"
"$pg" "${small[@]}" --out "$tmp/e.json" --export-instance "$tmp/e.yaml" --scene "$tmp/s.xyz" >"$tmp/out" 2>"$tmp/err"
check "unknown scene format: exit 2, one line, no other file written either" bash -c "test $? -eq 2 && grep -q 's.xyz' '$tmp/err' && test ! -e '$tmp/e.json' && test ! -e '$tmp/e.yaml' && test -z \"\$(ls -A '$tmp' | grep part)\""

# Errors: one line on stderr naming the culprit, exit 2, nothing written.
nothing() { test ! -e "$tmp/e.json" && test ! -e "$tmp/e.yaml" && test ! -s "$tmp/out" && test "$(wc -l <"$tmp/err")" -eq 1; }
"$pg" --task juggle --out "$tmp/e.json" --export-instance "$tmp/e.yaml" >"$tmp/out" 2>"$tmp/err"
check "unknown task: exit 2, one line naming it" bash -c "test $? -eq 2 && grep -q \"unknown task 'juggle'\" '$tmp/err'"
check "unknown task: nothing written" nothing
"$pg" --object "$tmp/none.obj" --out "$tmp/e.json" --export-instance "$tmp/e.yaml" >"$tmp/out" 2>"$tmp/err"
check "missing mesh: exit 2, one line naming it" bash -c "test $? -eq 2 && grep -q 'none.obj' '$tmp/err'"
check "missing mesh: nothing written" nothing
printf 'format: tvmmp-task/1\nname: far\nobject: {xy: [1.0, 0], yaw: 0}\nrefs: {weight: true}\nrvds: [[0, 0, 1, 0, 0, 0]]\ntrajectory: {translation: [0, 0, 0.05], steps: 2}\n' >"$tmp/far.yaml"
"$pg" --task "$tmp/far.yaml" --max-candidates 50 --out "$tmp/e.json" --export-instance "$tmp/e.yaml" >"$tmp/out" 2>"$tmp/err"
check "unreachable object: exit 2, one line saying so" bash -c "test $? -eq 2 && grep -q 'cannot reach' '$tmp/err'"
check "unreachable object: nothing written" nothing
"$pg" --max-candidates -3 >"$tmp/out" 2>"$tmp/err"
check "bad --max-candidates: exit 2, one line" bash -c "test $? -eq 2 && grep -q 'max-candidates' '$tmp/err'"
for bad in "--seed 1.5" "--seed -3" "--threads 0.5" "--max-candidates 0.5" "--whole-candidates -1" "--simulate=0"; do
  opt=${bad%% *}; opt=${opt%%=*}; export opt
  "$pg" $bad --out "$tmp/bad.json" >"$tmp/out" 2>"$tmp/err"
  check "$bad: exit 2, one line naming the option, nothing written" bash -c "test $? -eq 2 && grep -q -- \"\${opt}\" '$tmp/err' && test \$(wc -l <'$tmp/err') -eq 1 && test ! -e '$tmp/bad.json'"
done
# Inputs are never outputs (by file identity), outputs never share a file, devices and symlinks
# are written through.
cp "$src/configs/tasks/lift.yaml" "$tmp/t.yaml"
ln -s t.yaml "$tmp/t_link.yaml"
"$pg" --task "$tmp/t_link.yaml" --out "$tmp/./t.yaml" >"$tmp/out" 2>"$tmp/err"
check "--out naming the task (through a symlink): exit 2, named, the task intact" bash -c "test $? -eq 2 && grep -q 'refusing to overwrite an input' '$tmp/err' && cmp -s '$tmp/t.yaml' '$src/configs/tasks/lift.yaml'"
"$pg" --out "$tmp/same.json" --export-instance "$tmp/./same.json" >"$tmp/out" 2>"$tmp/err"
check "--out and --export-instance on one file: exit 2 before planning, nothing written" bash -c "test $? -eq 2 && grep -q 'name the same file' '$tmp/err' && test ! -e '$tmp/same.json'"
echo '{}' >"$tmp/target.json"
ln -s target.json "$tmp/link.json"
"$pg" --max-candidates 60 --refine-evaluations 2 --out "$tmp/link.json" --export-instance /dev/null >"$tmp/out" 2>"$tmp/err"
check "--out a symlink writes its target, the link stays; /dev/null stays a device" bash -c "test $? -eq 0 && test -L '$tmp/link.json' && grep -q '\"status\": \"ok\"' '$tmp/target.json' && test -c /dev/null"
"$pg" --max-candidates 60 --refine-evaluations 2 --out - >"$tmp/out" 2>"$tmp/err"
check "--out - is stdout" bash -c "test $? -eq 0 && grep -q '\"status\": \"ok\"' '$tmp/out' && test ! -e ./-"
# Duplicate keys and tab indentation are errors (two parsers would read two files); a FIFO is
# refused at once, not waited on.
printf 'format: tvmmp-object/1\nmesh: %s\nmass: 0.1\nmass: 0.2\nfriction: 0.5\n' "$src/meshes/ball.obj" >"$tmp/dup.yaml"
"$pg" --object "$tmp/dup.yaml" --out "$tmp/d.json" >"$tmp/out" 2>"$tmp/err"
check "a repeated YAML key: exit 2, one line naming the key and both lines" bash -c "test $? -eq 2 && grep -q \"dup.yaml: line 4: key 'mass' repeated (first at line 3)\" '$tmp/err' && test ! -e '$tmp/d.json'"
sed 's/^  /\t/' "$src/configs/tasks/lift.yaml" >"$tmp/tabs.yaml"
"$pg" --task "$tmp/tabs.yaml" >"$tmp/out" 2>"$tmp/err"
check "tab-indented YAML: exit 2, the line named" bash -c "test $? -eq 2 && grep -q 'tabs.yaml: line [0-9]*: a tab in the indentation' '$tmp/err'"
mkfifo "$tmp/pipe.yaml"
timeout 20 "$pg" --task "$tmp/pipe.yaml" >"$tmp/out" 2>"$tmp/err"
check "a FIFO as the task: exit 2 at once, not a regular file" bash -c "test $? -eq 2 && grep -q 'not a regular file' '$tmp/err'"
timeout 20 "$pg" --object "$tmp/pipe.yaml" >"$tmp/out" 2>"$tmp/err"
check "a FIFO as the object: exit 2 at once" bash -c "test $? -eq 2 && grep -q 'not a regular file' '$tmp/err'"
# --time-limit bounds every stage: a task with 3000 RVDS rows (every LP pair costly) stops at
# the limit, says so, and writes its result.
python3 -c "
import random
random.seed(1)
print('format: tvmmp-task/1\nname: many_rvds\nrefs: {weight: true}\nrvds:')
for _ in range(3000):
    print('  - [' + ', '.join('%.4f' % random.uniform(-1, 1) for _ in range(3)) + ', 0, 0, 0]')
print('trajectory: {translation: [0, 0, 0.05], steps: 10}')" >"$tmp/many.yaml"
"$pg" --task "$tmp/many.yaml" --time-limit 6 --out "$tmp/many.json" >"$tmp/out" 2>"$tmp/err"
check "a 3000-row RVDS under --time-limit 6: stops within 9 s, says time_limit" python3 -c "
import json; d = json.load(open('$tmp/many.json'))
assert d['candidates']['stopped_by'] == 'time_limit', d['candidates']
assert d['timings']['total'] < 9.0, d['timings']
assert d['status'] == 'ok' or 'time limit' in d['reason'] or 'within the time limit' in d['reason'], d['reason']"
python3 -c "
print('format: tvmmp-task/1\nname: too_many\nrefs: {weight: true}\nrvds:')
for _ in range(10001):
    print('  - [0, 0, 1, 0, 0, 0]')" >"$tmp/too_many.yaml"
"$pg" --task "$tmp/too_many.yaml" --out "$tmp/tm.json" >"$tmp/out" 2>"$tmp/err"
check "10001 RVDS rows: exit 2, the bound named, nothing written" bash -c "test $? -eq 2 && grep -q 'too_many.yaml: rvds: 10001 vectors, more than the 10000' '$tmp/err' && test ! -e '$tmp/tm.json'"
# Folders and symlink loops as inputs: exit 2 with the file named, no internal error.
mkdir -p "$tmp/folder.urdf"
ln -s loop_b.yaml "$tmp/loop_a.yaml"
ln -s loop_a.yaml "$tmp/loop_b.yaml"
for input in "--hand $tmp/folder.urdf" "--task $tmp/folder.urdf" "--object $tmp/loop_a.yaml" "--task $tmp/loop_a.yaml" "--hand $tmp/loop_a.yaml"; do
  "$pg" $input >"$tmp/out" 2>"$tmp/err"
  check "$input: exit 2, one line naming it" bash -c "test $? -eq 2 && test \$(wc -l <'$tmp/err') -eq 1 && grep -q '^error: $tmp/\(folder.urdf\|loop_a.yaml\)' '$tmp/err'"
done
# No grasp is a result also when exports were asked for: the JSON is written (status, reason,
# counts), the instance is not, exit 0, stderr says so. A 200 N shove that no grasp of the
# paper hand (1.05 N m joints) can resist: every candidate cannot hold.
sed 's/^refs: {weight: true}.*/refs: {weight: true, disturbances: [[200, 0, 0, 0, 0, 0]]}/; s/^name: lift/name: shove/' \
  "$src/configs/tasks/lift.yaml" >"$tmp/shove.yaml"
"$pg" --object "$src/configs/objects/ball.yaml" --task "$tmp/shove.yaml" --max-candidates 50 --out "$tmp/ng.json" --export-instance "$tmp/ng.yaml" >"$tmp/out" 2>"$tmp/err"
check "no grasp with --export-instance: exit 0, the JSON with its reason, no instance, a line on stderr" bash -c "test $? -eq 0 && python3 -c \"
import json; d = json.load(open('$tmp/ng.json')); assert d['status'] == 'no_grasp' and d['reason'] and 'candidates' in d, d.keys()
assert d['candidates']['rejected'].get('cannot_hold', 0) > 0, d['candidates']\" && test ! -e '$tmp/ng.yaml' && grep -q 'no grasp' '$tmp/err'"
exit $fail
