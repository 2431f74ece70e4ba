#!/usr/bin/env bash
# Command-line contract of `plan-grasp batch`: good and bad entries, resume after a partial
# output, shards that cover the manifest exactly once, and --jobs 2 giving the lines of --jobs 1.
#   cli_plan_grasp_batch_test.sh PLAN_GRASP_BINARY SOURCE_DIR
set -u
pg=$1
src=$(cd "$2" && pwd)
source "$(dirname "$0")/cli_lib.sh"
small=(--max-candidates 120 --refine-evaluations 4)
mkdir -p "$tmp/objs"
cp "$src/meshes/ball.obj" "$tmp/objs/"
cat >"$tmp/manifest.yaml" <<YAML
- {object: $src/configs/objects/ball.yaml}
- {object: objs/missing.obj}
- {object: objs/ball.obj, seed: 2}
- {object: $src/configs/objects/ball.yaml, task: far.yaml}
- {object: $src/configs/objects/ball.yaml, scale: 0.8, task: turn}
YAML
printf 'format: tvmmp-task/1\nname: far\nobject: {xy: [1.0, 0], yaw: 0}\nrefs: {weight: true}\nrvds: [[0, 0, 1, 0, 0, 0]]\ntrajectory: {translation: [0, 0, 0.05], steps: 2}\n' >"$tmp/far.yaml"

# The lines of a results file without timings, sorted, for comparisons.
norm() { python3 -c "
import json, sys
rows = []
for line in open(sys.argv[1]):
    d = json.loads(line); d.pop('timings', None); rows.append(json.dumps(d, sort_keys=True))
print('\n'.join(sorted(rows)))" "$1"; }
same() { diff <(norm "$1") <(norm "$2") >/dev/null && test -s "$1"; }

"$pg" batch "$tmp/manifest.yaml" --out "$tmp/r1.jsonl" "${small[@]}" >"$tmp/out" 2>"$tmp/err"
check "batch: exit 0, nothing on stdout" bash -c "test $? -eq 0 && test ! -s '$tmp/out'"
check "batch: one line per entry, good and bad" python3 -c "
import json
rows = {}
for line in open('$tmp/r1.jsonl'):
    d = json.loads(line); rows[d['entry']['index']] = d
assert sorted(rows) == [0, 1, 2, 3, 4], sorted(rows)
assert rows[0]['status'] == 'ok' and rows[0]['entry']['object'].endswith('ball.yaml') and rows[0]['object'] == 'ball'
assert rows[1]['status'] == 'error' and rows[1]['error'] == 'input' and 'missing.obj' in rows[1]['reason']
assert rows[2]['status'] in ('ok', 'no_grasp') and rows[2]['seed'] == 2
assert any('density 500' in n for n in rows[2]['notes']), rows[2]['notes']  # a bare mesh
assert rows[3]['status'] == 'error' and rows[3]['error'] == 'unreachable' and 'cannot reach' in rows[3]['reason']
assert rows[4]['entry']['scale'] == 0.8 and rows[4]['task'] == 'turn' and rows[4]['status'] in ('ok', 'no_grasp')
assert abs(rows[4]['object_mass'] - 0.1019 * 0.8 ** 3) < 1e-12, rows[4]['object_mass']
"
check "batch: summary line on stderr" bash -c "grep -q '5 entries (shard 0/1): .* ok, .* failed (1 input, .*1 unreachable), 0 skipped' '$tmp/err'"

# Resume: a copy cut in the middle of its third line plans only what is missing.
head -c "$(( $(head -n 2 "$tmp/r1.jsonl" | wc -c) + 40 ))" "$tmp/r1.jsonl" >"$tmp/r2.jsonl"
"$pg" batch "$tmp/manifest.yaml" --out "$tmp/r2.jsonl" "${small[@]}" 2>"$tmp/err"
check "resume: 2 skipped, the partial line replaced" bash -c "grep -q ', 2 skipped' '$tmp/err' && test \$(wc -l <'$tmp/r2.jsonl') -eq 5"
check "resume: the same lines as one run" same "$tmp/r1.jsonl" "$tmp/r2.jsonl"
"$pg" batch "$tmp/manifest.yaml" --out "$tmp/r2.jsonl" "${small[@]}" 2>"$tmp/err"
check "rerun of a finished batch: all skipped" bash -c "grep -q '0 ok, 0 failed, 5 skipped' '$tmp/err' && test \$(wc -l <'$tmp/r2.jsonl') -eq 5"

# kill -9 at random moments (the seed is printed; TVMMP_KILL_SEED repeats a run), each time
# resumed with the same --out, until a run ends on its own: every entry exactly once, no line
# cut or doubled, the lines of the uninterrupted run (timings aside). Six kills at most, each
# 0.2-5 s into a run, then a run to the end.
kill_seed=${TVMMP_KILL_SEED:-$(( $(date +%s) % 32768 ))}
echo "kill -9 test: seed $kill_seed"
RANDOM=$kill_seed
kills=0
for round in $(seq 1 6); do
  "$pg" batch "$tmp/manifest.yaml" --out "$tmp/k.jsonl" --jobs 2 "${small[@]}" 2>/dev/null &
  pid=$!
  sleep "$(( RANDOM % 5 )).$(( 2 + RANDOM % 8 ))"
  kill -9 "$pid" 2>/dev/null
  wait "$pid" 2>/dev/null
  rc=$?
  [ $rc -eq 0 ] && break
  [ $rc -eq 137 ] && kills=$(( kills + 1 ))
  python3 -c "
import json, sys
lines = open('$tmp/k.jsonl').read().split('\n')
seen = set()
for l in lines[:-1]:  # complete lines; the last piece may be a cut line
    i = json.loads(l)['entry']['index']
    assert i not in seen, 'entry %d twice' % i
    seen.add(i)" || { echo "FAIL after kill $kills: a complete line is broken or doubled"; fail=1; }
done
"$pg" batch "$tmp/manifest.yaml" --out "$tmp/k.jsonl" "${small[@]}" 2>/dev/null
check "kill -9 $kills times, resumed: every entry once, the lines of one run" bash -c "test $kills -ge 2 && test \$(wc -l <'$tmp/k.jsonl') -eq 5 && $(declare -f norm same); same '$tmp/r1.jsonl' '$tmp/k.jsonl'"

# Shards 0/2 and 1/2 cover the manifest once; --jobs 2 gives the lines of --jobs 1.
"$pg" batch "$tmp/manifest.yaml" --out "$tmp/s.jsonl" --shard 0/2 --jobs 2 "${small[@]}" 2>/dev/null
"$pg" batch "$tmp/manifest.yaml" --out "$tmp/s.jsonl" --shard 1/2 --jobs 2 "${small[@]}" 2>/dev/null
check "shards 0/2 + 1/2 with --jobs 2: each entry once, the lines of --jobs 1" same "$tmp/r1.jsonl" "$tmp/s.jsonl"

# --scene-dir: a scene and two PNGs per grasp found, none for the failed entries.
"$pg" batch "$tmp/manifest.yaml" --out "$tmp/sc.jsonl" --scene-dir "$tmp/scenes" "${small[@]}" 2>/dev/null
check "--scene-dir: GLB, scene and profile PNGs for each ok entry only" python3 -c "
import json, os
ok = [json.loads(l) for l in open('$tmp/sc.jsonl')]
ok = sorted('%d_%s' % (d['entry']['index'], d['object']) for d in ok if d['status'] == 'ok')
files = sorted(os.listdir('$tmp/scenes'))
want = sorted(s + x for s in ok for x in ['.glb', '_scene.png', '_profile.png'])
assert ok and files == want, (files, want)
"

# Bad manifests and options: exit 2, one line, nothing written.
echo "- {objec: ball.obj}" >"$tmp/bad.yaml"
"$pg" batch "$tmp/bad.yaml" --out "$tmp/e.jsonl" >"$tmp/out" 2>"$tmp/err"
check "unknown manifest key: exit 2, one line naming it, nothing written" bash -c "test $? -eq 2 && grep -q \"entry 0: unknown key 'objec'\" '$tmp/err' && test \$(wc -l <'$tmp/err') -eq 1 && test ! -e '$tmp/e.jsonl'"
"$pg" batch "$tmp/manifest.yaml" --out "$tmp/e.jsonl" --shard 2/2 >"$tmp/out" 2>"$tmp/err"
check "bad --shard: exit 2, nothing written" bash -c "test $? -eq 2 && grep -q 'shard' '$tmp/err' && test ! -e '$tmp/e.jsonl'"
for bad in "--shard 1/99999999999" "--jobs 0.5" "--max-candidates 1e3"; do
  opt=${bad%% *}; export opt
  "$pg" batch "$tmp/manifest.yaml" --out "$tmp/e.jsonl" $bad >"$tmp/out" 2>"$tmp/err"
  check "$bad: exit 2, one line naming the option, nothing written" bash -c "test $? -eq 2 && grep -q -- \"\${opt}\" '$tmp/err' && test \$(wc -l <'$tmp/err') -eq 1 && test ! -e '$tmp/e.jsonl'"
done
"$pg" batch "$tmp/manifest.yaml" >"$tmp/out" 2>"$tmp/err"
check "no --out: exit 2" bash -c "test $? -eq 2 && grep -q -- '--out' '$tmp/err'"
# An entry whose object file has a wrong YAML type (a list where the mesh path belongs) is that
# entry's error line; the entries after it still run.
printf 'format: tvmmp-object/1\nmesh: [a, b]\nmass: 0.1\nfriction: 0.5\n' >"$tmp/typed.yaml"
printf -- '- {object: typed.yaml}\n- {object: %s/configs/objects/ball.yaml}\n' "$src" >"$tmp/typed_manifest.yaml"
"$pg" batch "$tmp/typed_manifest.yaml" --out "$tmp/t.jsonl" "${small[@]}" >"$tmp/out" 2>"$tmp/err"
check "a wrong YAML type in one entry's file: its error line, the next entry runs" python3 -c "
import json
rows = [json.loads(l) for l in open('$tmp/t.jsonl')]
assert len(rows) == 2, rows
bad = [r for r in rows if r['entry']['index'] == 0][0]
good = [r for r in rows if r['entry']['index'] == 1][0]
assert bad['status'] == 'error' and bad['error'] == 'input', bad
assert good['status'] == 'ok', good['status']"
# The manifest is never the output; a second batch on a locked --out is refused.
cp "$tmp/manifest.yaml" "$tmp/m_copy.yaml"
"$pg" batch "$tmp/manifest.yaml" --out "$tmp/./manifest.yaml" "${small[@]}" >"$tmp/out" 2>"$tmp/err"
check "batch --out naming the manifest: exit 2, the manifest intact" bash -c "test $? -eq 2 && grep -q 'refusing to overwrite an input' '$tmp/err' && cmp -s '$tmp/manifest.yaml' '$tmp/m_copy.yaml'"
python3 -c "
import fcntl, subprocess, sys
f = open('$tmp/locked.jsonl', 'a'); fcntl.flock(f, fcntl.LOCK_EX)
r = subprocess.run(['$pg', 'batch', '$tmp/manifest.yaml', '--out', '$tmp/locked.jsonl'], capture_output=True, text=True)
sys.exit(0 if r.returncode == 2 and 'locked' in r.stderr else 1)"
check "batch on an --out another batch holds: exit 2, says it is locked" test $? -eq 0
exit $fail
