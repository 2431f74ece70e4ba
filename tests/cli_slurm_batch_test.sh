#!/usr/bin/env bash
# planner/README.md's Slurm job-array example, run for real: a one-node Slurm cluster (Debian's
# slurm-wlm and munge) started on localhost in a temporary folder, the README's sbatch script
# submitted as a 4-task array over the shards of a manifest, the shards' files merged and
# compared with a single-process batch of the same manifest (timings aside).
#   cli_slurm_batch_test.sh BUILD_DIR SOURCE_DIR
# Exits 77 (ctest: skipped) with a line saying why where Slurm cannot start here (not
# installed, not root); with TVMMP_REQUIRE_SLURM=1 (as .ci/run sets) that is a failure instead.
set -u
build=$(cd "$1" && pwd)
src=$(cd "$2" && pwd)
source "$(dirname "$0")/cli_lib.sh"

skip() {
  echo "SKIP cli.slurm_batch: $*"
  if [ "${TVMMP_REQUIRE_SLURM:-0}" = 1 ]; then echo "FAIL TVMMP_REQUIRE_SLURM=1 but Slurm cannot run here"; exit 1; fi
  exit 77
}
for cmd in slurmctld slurmd sbatch scontrol sinfo munged munge; do
  command -v "$cmd" >/dev/null || skip "'$cmd' not found (Debian: apt-get install slurm-wlm munge)"
done
[ "$(id -u)" -eq 0 ] || skip "slurmd must run as root to start jobs (run the suite as root, as CI does)"

# The cluster lives in a short folder (munge's socket path must stay under 108 bytes); its
# ports are picked from the process id so a stale cluster of another run does not answer.
c=$(mktemp -d /tmp/tvmmp-slurm.XXXXXX)
chmod 755 "$c"
mkdir -p "$c/state" "$c/spool" "$c/log" "$c/work"
port=$(( 20000 + ($$ % 15000) * 2 ))
node=$(hostname -s)
export SLURM_CONF=$c/slurm.conf
stop_cluster() {
  scontrol shutdown >/dev/null 2>&1
  for p in slurmctld slurmd munged; do
    [ -f "$c/$p.pid" ] && kill "$(cat "$c/$p.pid")" 2>/dev/null
  done
  sleep 1
  for p in slurmctld slurmd munged; do
    [ -f "$c/$p.pid" ] && kill -9 "$(cat "$c/$p.pid")" 2>/dev/null
  done
  rm -rf "$c" "$tmp"
}
trap stop_cluster EXIT

head -c 1024 /dev/urandom >"$c/munge.key" && chmod 600 "$c/munge.key"
munged --force --socket="$c/munge.sock" --key-file="$c/munge.key" --log-file="$c/log/munged.log" \
  --pid-file="$c/munged.pid" --seed-file="$c/munged.seed" || skip "munged did not start: $(tail -n 1 "$c/log/munged.log" 2>/dev/null)"
cat >"$c/slurm.conf" <<EOF
ClusterName=tvmmp-test
SlurmctldHost=$node(127.0.0.1)
SlurmctldPort=$port
SlurmdPort=$(( port + 1 ))
AuthType=auth/munge
AuthInfo=socket=$c/munge.sock
CredType=cred/munge
SlurmUser=root
SlurmdUser=root
StateSaveLocation=$c/state
SlurmdSpoolDir=$c/spool
SlurmctldPidFile=$c/slurmctld.pid
SlurmdPidFile=$c/slurmd.pid
SlurmctldLogFile=$c/log/slurmctld.log
SlurmdLogFile=$c/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
ReturnToService=2
NodeName=$node NodeAddr=127.0.0.1 CPUs=$(nproc) State=UNKNOWN
PartitionName=test Nodes=$node Default=YES MaxTime=INFINITE State=UP
EOF
slurmctld -c || skip "slurmctld did not start: $(tail -n 2 "$c/log/slurmctld.log" 2>/dev/null | tr '\n' ' ')"
slurmd || skip "slurmd did not start: $(tail -n 2 "$c/log/slurmd.log" 2>/dev/null | tr '\n' ' ')"
up=0
for _ in $(seq 1 60); do
  if sinfo -h -N -o '%T' 2>/dev/null | grep -qx idle; then up=1; break; fi
  sleep 0.5
done
[ $up -eq 1 ] || skip "the node did not come up in 30 s: $(sinfo -h -N -o '%T %E' 2>&1 | head -n 1); $(tail -n 1 "$c/log/slurmd.log" 2>/dev/null)"
echo "ok   a one-node Slurm cluster on $node, port $port ($(sinfo -V))"

# planner/README.md's job script, verbatim: the block that starts with #SBATCH --array.
python3 - "$src/planner/README.md" "$c/work/job.sh" <<'PY'
import re, sys
text = open(sys.argv[1]).read()
blocks = re.findall(r"```sh\n(#!/bin/bash\n#SBATCH --array.*?)```", text, re.S)
assert len(blocks) == 1, "planner/README.md: expected one sbatch script block, found %d" % len(blocks)
open(sys.argv[2], "w").write(blocks[0])
PY
check "the README's sbatch script found" test -s "$c/work/job.sh"

# A manifest with planned grasps of two objects and two failing entries (a missing mesh, an
# unreachable placement); the work folder has that page's relative paths (./build, manifest.yaml).
ln -s "$build" "$c/work/build"
cp "$src/meshes/ball.obj" "$c/work/"
printf 'format: tvmmp-task/1\nname: far\nobject: {xy: [1.0, 0], yaw: 0}\nrefs: {weight: true}\nrvds: [[0, 0, 1, 0, 0, 0]]\ntrajectory: {translation: [0, 0, 0.05], steps: 2}\n' >"$c/work/far.yaml"
cat >"$c/work/manifest.yaml" <<YAML
- {object: $src/configs/objects/ball.yaml}
- {object: missing.obj}
- {object: ball.obj, seed: 2}
- {object: $src/configs/objects/ball.yaml, task: far.yaml}
- {object: $src/configs/objects/box.yaml, seed: 3}
- {object: $src/configs/objects/ball.yaml, scale: 0.8, task: turn}
YAML

# Two array tasks at a time on the 2-core node (the script asks for 2 cores per task).
(cd "$c/work" && sbatch --parsable --wait --array=0-3 --cpus-per-task=1 -o "$c/work/slurm-%A_%a.out" job.sh >"$c/sbatch.out" 2>"$c/sbatch.err")
rc=$?
check "sbatch --array=0-3 --wait: exit 0" bash -c "test $rc -eq 0 || { cat '$c/sbatch.err' '$c'/work/slurm-*.out; false; }"
check "four shard files, one per array task" bash -c "test \$(ls '$c'/work/results.*.jsonl | wc -l) -eq 4"
(cd "$c/work" && cat results.*.jsonl >results.jsonl)

# The same manifest in one process.
"$build/apps/plan-grasp" batch "$c/work/manifest.yaml" --out "$tmp/single.jsonl" 2>"$tmp/err"
check "single-process batch: exit 0" test $? -eq 0
check "the merged array equals the single-process batch: each entry once, the same lines" python3 - "$c/work/results.jsonl" "$tmp/single.jsonl" <<'PY'
import json, sys
def rows(path):
    out = {}
    for line in open(path):
        d = json.loads(line)
        i = d["entry"]["index"]
        assert i not in out, "%s: entry %d twice" % (path, i)
        d.pop("timings", None)
        out[i] = d
    return out
a, b = rows(sys.argv[1]), rows(sys.argv[2])
assert sorted(a) == list(range(6)) and sorted(b) == list(range(6)), (sorted(a), sorted(b))
for i in a:
    assert a[i] == b[i], "entry %d differs" % i
assert sum(d["status"] == "ok" for d in a.values()) >= 3
PY
exit $fail
