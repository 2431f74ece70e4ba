#!/usr/bin/env bash
# The checked-in hostile files of tests/fuzz/corpus (each one a crash, hang, abort or silent
# acceptance found by hand or by fuzz_tests), plus generated ones too big or too special to check
# in (elements nested 100,000 deep, a FIFO, a folder, a symlink loop), through the command-line
# tools. Every one must give exit 2, one line on stderr naming the file, nothing on stdout and no
# output file. The file's name prefix picks the tool: ply_/obj_ mesh-info, instance_ tvmmp
# measure and polytope, hand_ hand-info, actuator_ hand-info on a hand using it, task_ and object_
# plan-grasp, manifest_ plan-grasp batch.
#   cli_corpus_test.sh APPS_DIR SOURCE_DIR
set -u
apps=$(cd "$1" && pwd)
src=$(cd "$2" && pwd)
source "$src/tests/cli_lib.sh"
corpus=$src/tests/fuzz/corpus

# expect_refused NAME FILE COMMAND...: exit 2, one stderr line naming FILE's basename, no stdout,
# nothing written to $tmp/out.*. A hang is a failure after $limit s (default 60).
expect_refused() {
  local name=$1 file=$2; shift 2
  rm -f "$tmp"/out.*
  timeout "${limit:-60}" "$@" >"$tmp/stdout" 2>"$tmp/stderr"
  local rc=$? base
  base=$(basename "$file")
  if [ $rc -eq 2 ] && [ "$(wc -l <"$tmp/stderr")" -eq 1 ] && grep -qF -- "$base" "$tmp/stderr" && [ ! -s "$tmp/stdout" ] &&
     ! ls "$tmp"/out.* >/dev/null 2>&1; then
    echo "ok   $name: $(head -c 160 "$tmp/stderr")"
  else
    echo "FAIL $name: exit $rc (124: a hang), stderr $(wc -l <"$tmp/stderr") line(s):"
    head -c 600 "$tmp/stderr"
    fail=1
  fi
}

run_case() {
  local f=$1 base
  base=$(basename "$f")
  case "$base" in
    ply_* | obj_*) expect_refused "mesh-info $base" "$f" "$apps/mesh-info" "$f" ;;
    instance_*)
      expect_refused "tvmmp measure $base" "$f" "$apps/tvmmp" measure "$f"
      expect_refused "tvmmp polytope $base" "$f" "$apps/tvmmp" polytope "$f" ;;
    hand_*) expect_refused "hand-info $base" "$f" "$apps/hand-info" "$f" ;;
    actuator_*)  # through the paper hand, its actuator replaced by this one
      sed "s|../actuators/re25_118752_g40.yaml|$f|" "$src/configs/hands/paper_hand.yaml" >"$tmp/hand_with_actuator.yaml"
      expect_refused "hand-info with $base" "$f" "$apps/hand-info" "$tmp/hand_with_actuator.yaml" ;;
    task_*) expect_refused "plan-grasp --task $base" "$f" "$apps/plan-grasp" --object "$src/configs/objects/box.yaml" --task "$f" --out "$tmp/out.json" ;;
    object_*) expect_refused "plan-grasp --object $base" "$f" "$apps/plan-grasp" --object "$f" --out "$tmp/out.json" ;;
    manifest_*) expect_refused "plan-grasp batch $base" "$f" "$apps/plan-grasp" batch "$f" --out "$tmp/out.jsonl" ;;
    *) echo "FAIL $base: no tool for this prefix"; fail=1 ;;
  esac
}

for f in "$corpus"/*; do run_case "$f"; done

# Generated: too large or too special to check in.
python3 - "$tmp" <<'PY'
import sys
d = sys.argv[1]
n = 100000
open(d + "/hand_deep.urdf", "w").write('<robot name="r">' + "<link>" * n + "</link>" * n + "</robot>")
n = 20000
open(d + "/ply_deep.dae", "w").write('<?xml version="1.0"?><COLLADA version="1.4.1"><library_visual_scenes><visual_scene id="s">' +
                                     "<node>" * n + "</node>" * n + '</visual_scene></library_visual_scenes></COLLADA>')
PY
mv "$tmp/ply_deep.dae" "$tmp/mesh_deep.dae"
# An alias bomb ("billion laughs": 10^9 scalars from nine levels of ten aliases) as a value in
# every YAML format, each refused in well under the 5 s allowed here.
mkdir -p "$tmp/bombs"
python3 - "$tmp" <<'PY'
import sys
d = sys.argv[1]
anchors = "b0: &b0 [" + ", ".join(["lol"] * 10) + "]\n"
for i in range(1, 9):
    anchors += "b%d: &b%d [" % (i, i) + ", ".join(["*b%d" % (i - 1)] * 10) + "]\n"
for name, key in [("object_bomb.yaml", "mesh"), ("task_bomb.yaml", "steps"), ("manifest_bomb.yaml", "objects"), ("hand_bomb.yaml", "fingers"),
                  ("actuator_bomb.yaml", "gear_ratio"), ("instance_bomb_refs.yaml", "refs"), ("instance_bomb_format.yaml", "format")]:
    open(d + "/bombs/" + name, "w").write(anchors + key + ": *b8\n")
# And lists nested 100,000 deep, flow and block style.
open(d + "/bombs/task_deep_flow.yaml", "w").write("steps: " + "[" * 100000 + "]" * 100000 + "\n")
open(d + "/bombs/object_deep_block.yaml", "w").write("".join(" " * i + "-\n" for i in range(20000)))
PY
for f in "$tmp"/bombs/*; do limit=5 run_case "$f"; done

expect_refused "hand-info: elements nested 100000 deep" "$tmp/hand_deep.urdf" "$apps/hand-info" "$tmp/hand_deep.urdf"
expect_refused "mesh-info: COLLADA nodes nested 20000 deep" "$tmp/mesh_deep.dae" "$apps/mesh-info" "$tmp/mesh_deep.dae"
mkfifo "$tmp/mesh_fifo.obj"
expect_refused "mesh-info: a FIFO" "$tmp/mesh_fifo.obj" "$apps/mesh-info" "$tmp/mesh_fifo.obj"
mkdir "$tmp/hand_folder.yaml"
expect_refused "hand-info: a folder" "$tmp/hand_folder.yaml" "$apps/hand-info" "$tmp/hand_folder.yaml"
ln -s "$tmp/loop_b.yaml" "$tmp/loop_a.yaml" && ln -s "$tmp/loop_a.yaml" "$tmp/loop_b.yaml"
expect_refused "tvmmp measure: a symlink loop" "$tmp/loop_a.yaml" "$apps/tvmmp" measure "$tmp/loop_a.yaml"
expect_refused "plan-grasp batch: a symlink loop as manifest" "$tmp/loop_a.yaml" "$apps/plan-grasp" batch "$tmp/loop_a.yaml" --out "$tmp/out.jsonl"
exit $fail
