#!/usr/bin/env python3
"""Simulation study: do planned grasps hold in MuJoCo?

Plans {ball, box, cylinder, mug} x {lift, hold} x seeds with the paper's hand and the Allegro
hand, without and with --simulate, and replays every grasp found with simulate-grasp: the force
controller, the position controller executing the plan's pre-grasp, approach, grasp and squeeze
targets, the same from the grasp (with the servo stiffness the targets assume, and halved and
doubled), and with --friction-variant the force controller at 80 % of the planned friction. Prints one line per run and a table of pass rates; writes every
result to --out.

    tests/benchmarks/sim_study.py --build build --out /tmp/sim_study [--seeds 1,2,3,4,5]
        [--hands paper_hand,allegro_right] [--objects ball,box,cylinder,mug] [--tasks lift,hold]
        [--no-simulate-runs] [--friction-variant] [--extra "--friction-safety 1.25"]

Standard library only. About 90 minutes for the full grid on 2 cores.
"""
import argparse
import json
import os
import subprocess
import sys
import time


def run(cmd):
    t = time.time()
    p = subprocess.run(cmd, capture_output=True, text=True)
    return p, time.time() - t


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default="build")
    ap.add_argument("--out", default="sim_study")
    ap.add_argument("--seeds", default="1,2,3,4,5")
    ap.add_argument("--hands", default="paper_hand,allegro_right")
    ap.add_argument("--objects", default="ball,box,cylinder,mug")
    ap.add_argument("--tasks", default="lift,hold")
    ap.add_argument("--extra", default="", help="more plan-grasp options")
    ap.add_argument("--no-simulate-runs", action="store_true", help="skip the plan-grasp --simulate runs")
    ap.add_argument("--friction-variant", action="store_true", help="also the force controller at 80 %% of the friction")
    a = ap.parse_args()
    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    plan = os.path.join(a.build, "apps", "plan-grasp")
    simulate = os.path.join(a.build, "apps", "simulate-grasp")
    os.makedirs(a.out, exist_ok=True)
    variants = [("force", []), ("position", ["--controller", "position"]),
                ("position from the grasp", ["--controller", "position", "--no-approach"]),
                ("from the grasp, K x0.5", ["--controller", "position", "--no-approach", "--servo-scale", "0.5"]),
                ("from the grasp, K x2", ["--controller", "position", "--no-approach", "--servo-scale", "2"])]
    if a.friction_variant:
        variants.append(("force, mu x0.8", ["--friction-scale", "0.8"]))
    modes = [("plan", [])] + ([] if a.no_simulate_runs else [("plan --simulate", ["--simulate"])])
    table = {}  # (mode, hand) -> counts
    sim_seconds = []
    for mode, mode_args in modes:
        for hand in a.hands.split(","):
            counts = table.setdefault((mode, hand), {"runs": 0, "planned": 0, **{v: 0 for v, _ in variants}})
            for obj in a.objects.split(","):
                for task in a.tasks.split(","):
                    for seed in a.seeds.split(","):
                        name = f"{'sim_' if mode_args else ''}{hand}_{obj}_{task}_{seed}"
                        out = os.path.join(a.out, name + ".json")
                        cmd = [plan, "--object", os.path.join(root, "configs", "objects", obj + ".yaml"), "--task", task,
                               "--hand", hand, "--seed", seed, "--out", out] + mode_args + a.extra.split()
                        p, seconds = run(cmd)
                        counts["runs"] += 1
                        if p.returncode != 0:
                            print(f"{mode:16} {hand} {obj} {task} {seed}: error {p.stderr.strip()[:100]}", flush=True)
                            continue
                        r = json.load(open(out))
                        if r["status"] != "ok":
                            print(f"{mode:16} {hand} {obj} {task} {seed}: no grasp ({seconds:.1f} s): {r['reason'][:90]}", flush=True)
                            continue
                        counts["planned"] += 1
                        verdicts = []
                        for v, v_args in variants:
                            q, sim_time = run([simulate, out, "--json"] + v_args)
                            s = json.loads(q.stdout) if q.returncode == 0 else {"passed": False, "reason": q.stderr.strip()}
                            if v == "force":
                                sim_seconds.append(s.get("wall_seconds", sim_time))
                            counts[v] += bool(s["passed"])
                            verdicts.append(f"{v}: {'pass' if s['passed'] else 'FAIL (' + (s.get('reason') or '')[:50] + ')'}")
                        m = r["friction_margin"]
                        print(f"{mode:16} {hand} {obj} {task} {seed}: min TVMMP {r['min_tvmmp']:.3f}, mu needed "
                              f"{m['required_mu'] if m['required_mu'] is None else round(m['required_mu'], 3)} of {r['friction']}, "
                              f"{seconds:.1f} s; " + "; ".join(verdicts), flush=True)
    print()
    print("| run | hand | planned | " + " | ".join(v for v, _ in variants) + " |")
    print("| --- | --- | --- | " + " | ".join("---" for _ in variants) + " |")
    for (mode, hand), c in table.items():
        n = c["planned"]
        cells = [f"{c[v]}/{n} ({100.0 * c[v] / n:.0f} %)" if n else "-" for v, _ in variants]
        print(f"| {mode} | {hand} | {n}/{c['runs']} | " + " | ".join(cells) + " |")
    if sim_seconds:
        sim_seconds.sort()
        print(f"\nsimulate-grasp wall time per grasp: median {sim_seconds[len(sim_seconds) // 2]:.2f} s, "
              f"max {sim_seconds[-1]:.2f} s ({len(sim_seconds)} grasps)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
