#!/usr/bin/env python3
"""Plans a grasp with tvmmp and plots its TVMMP along the task's trajectory.

    PYTHONPATH=build/python python3 apps/plan_and_plot.py --out profile.png
    python3 apps/plan_and_plot.py --object mug --task lift --seed 3 --out mug.png

Writes the PNG (matplotlib, no display needed) and prints the grasp's minimum TVMMP."""
import argparse
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import tvmmp  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--object", default=None, help="object name or file (default: the ball)")
    ap.add_argument("--task", default="lift")
    ap.add_argument("--hand", default="paper_hand")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--max-candidates", type=int, default=1500)
    ap.add_argument("--out", required=True, help="the PNG to write")
    a = ap.parse_args()
    try:
        r = tvmmp.plan_grasp(object=a.object, task=a.task, hand=a.hand, seed=a.seed, max_candidates=a.max_candidates)
    except ValueError as e:
        print(f"plan_and_plot: {e}", file=sys.stderr)
        return 2
    if r["status"] != "ok":
        print(f"plan_and_plot: no grasp (seed {a.seed}): {r['reason']}", file=sys.stderr)
        return 1
    s = [p["s"] for p in r["profile"]]
    t = [p["tvmmp"] for p in r["profile"]]
    fig, ax = plt.subplots(figsize=(6, 3.5))
    ax.plot(s, t, marker="o")
    ax.axhline(r["min_tvmmp"], color="gray", linestyle="--", label=f"min {r['min_tvmmp']:.3f}")
    ax.set_xlabel("s (0 = start, 1 = end of the trajectory)")
    ax.set_ylabel("TVMMP [m/s or rad/s, as the RVDS]")
    ax.set_title(f"{r['hand']} {r['task']}s {r['object']} (seed {r['seed']})")
    ax.set_ylim(0, 1.15 * max(t))
    ax.legend()
    fig.tight_layout()
    fig.savefig(a.out, dpi=100)
    print(f"min TVMMP {r['min_tvmmp']:.4f} along {r['task']}; profile written to {a.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
