#!/usr/bin/env python3
"""YCB benchmark: every shipped hand on the YCB objects, lift.

For each hand x object x seed, runs `plan-grasp --task lift` (default options otherwise) and, for
every grasp found, `simulate-grasp` (the force controller and the position controller). Prints one
line per run, then a table per hand (found, held and lifted, median and worst time), and writes
every result and one JSON line per run to --out.

    tests/benchmarks/ycb_benchmark.py --build build --out /tmp/ycb \\
        [--objects-dir ../shared/testdata/ycb | meshes/ycb] [--objects apple,banana] \\
        [--hands allegro_right,shadow,leap,barrett_bh8,coupled_hand,paper_hand_free] \\
        [--seeds 1,2,3] [--threads 2] [--extra "--time-limit 30"]

--objects-dir takes a folder of `NAME.yaml` object configs (tvmmp-object/1) or bare meshes; the
default is the five shipped examples (configs/objects/ycb_*.yaml). Standard library only. The
full grid (6 hands x 30 objects x 3 seeds) takes hours on 2 cores: it is a study, not a test.
"""
import argparse
import glob
import json
import os
import statistics

from sim_study import run  # a command's result and its wall time

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

# Hand names for --hands: a name plan-grasp knows, or a file in configs/hands.
HANDS = {
    "allegro_right": "allegro_right",
    "shadow": os.path.join(ROOT, "configs", "hands", "shadow_hand", "shadow_hand_right.urdf"),
    "leap": os.path.join(ROOT, "configs", "hands", "leap_hand", "leap_hand_right.urdf"),
    "barrett_bh8": "barrett_bh8",
    "coupled_hand": "coupled_hand",
    "paper_hand_free": os.path.join(ROOT, "configs", "hands", "paper_hand_free.yaml"),
}


def objects(a):
    if a.objects_dir:
        files = sorted(glob.glob(os.path.join(a.objects_dir, "*.yaml"))) or sorted(glob.glob(os.path.join(a.objects_dir, "*.obj")))
        found = {os.path.splitext(os.path.basename(f))[0]: f for f in files}
    else:
        files = sorted(glob.glob(os.path.join(ROOT, "configs", "objects", "ycb_*.yaml")))
        found = {os.path.splitext(os.path.basename(f))[0][4:]: f for f in files}
    if a.objects:
        missing = [o for o in a.objects.split(",") if o not in found]
        if missing:
            raise SystemExit(f"ycb_benchmark: no object {', '.join(missing)} in {a.objects_dir or 'configs/objects/ycb_*.yaml'}")
        found = {o: found[o] for o in a.objects.split(",")}
    return found


def simulate(simulate_grasp, out, extra):
    q, _ = run([simulate_grasp, out, "--json"] + extra)
    if q.returncode != 0:
        return {"passed": False, "reason": q.stderr.strip()[:120]}
    s = json.loads(q.stdout)
    return {"passed": bool(s["passed"]), "reason": s.get("reason") or ""}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default="build")
    ap.add_argument("--out", default="ycb_benchmark")
    ap.add_argument("--objects-dir", default="")
    ap.add_argument("--objects", default="")
    ap.add_argument("--hands", default=",".join(HANDS))
    ap.add_argument("--seeds", default="1,2,3")
    ap.add_argument("--threads", default="2")
    ap.add_argument("--extra", default="", help="more plan-grasp options")
    ap.add_argument("--no-simulate", action="store_true", help="plan only")
    a = ap.parse_args()
    plan = os.path.join(a.build, "apps", "plan-grasp")
    simulate_grasp = os.path.join(a.build, "apps", "simulate-grasp")
    os.makedirs(a.out, exist_ok=True)
    objs = objects(a)
    lines = open(os.path.join(a.out, "runs.jsonl"), "w")
    table = {}
    for hand in a.hands.split(","):
        if hand not in HANDS:
            raise SystemExit(f"ycb_benchmark: unknown hand '{hand}' (known: {', '.join(HANDS)})")
        t = table.setdefault(hand, {"runs": 0, "found": 0, "force": 0, "position": 0, "times": [], "zero": 0})
        for name, path in objs.items():
            for seed in a.seeds.split(","):
                out = os.path.join(a.out, f"{hand}_{name}_{seed}.json")
                cmd = [plan, "--object", path, "--hand", HANDS[hand], "--task", "lift", "--seed", seed,
                       "--threads", a.threads, "--out", out] + a.extra.split()
                p, seconds = run(cmd)
                t["runs"] += 1
                t["times"].append(seconds)
                row = {"hand": hand, "object": name, "seed": int(seed), "seconds": round(seconds, 2)}
                if p.returncode != 0:
                    row.update(status="error", reason=p.stderr.strip()[:200])
                else:
                    r = json.load(open(out))
                    row.update(status=r["status"], reason=r.get("reason") or "", min_tvmmp=r.get("min_tvmmp"))
                    if r["status"] == "ok":
                        t["found"] += 1
                        t["zero"] += (r.get("min_tvmmp") or 0.0) <= 0.0
                        if not a.no_simulate:
                            for v, extra in (("force", []), ("position", ["--controller", "position"])):
                                row[v] = simulate(simulate_grasp, out, extra)
                                t[v] += row[v]["passed"]
                lines.write(json.dumps(row) + "\n")
                lines.flush()
                verdict = "; ".join(f"{v}: {'pass' if row[v]['passed'] else 'FAIL ' + row[v]['reason'][:40]}"
                                    for v in ("force", "position") if v in row)
                what = (f"min TVMMP {row['min_tvmmp']:.4g}" if row["status"] == "ok" else row["reason"][:90])
                print(f"{hand:15} {name:20} {seed}: {row['status']:8} {seconds:6.1f} s  {what}  {verdict}", flush=True)
    print()
    print("| hand | runs | found | min TVMMP 0 | held and lifted (force) | (position) | median time [s] | worst [s] |")
    print("| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: |")
    for hand, t in table.items():
        med = statistics.median(t["times"]) if t["times"] else 0.0
        worst = max(t["times"]) if t["times"] else 0.0
        print(f"| {hand} | {t['runs']} | {t['found']} | {t['zero']} | {t['force']} | {t['position']} | {med:.1f} | {worst:.1f} |")


if __name__ == "__main__":
    main()
