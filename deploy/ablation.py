#!/usr/bin/env python3
"""Trains the paper's recipe and our changes to it one at a time, and prints the ablation table.

  python3 deploy/ablation.py [--build DIR] [--episodes-per-stage N] [--only a,b] [--out DIR]

Every variant is `uavcr-train train --preset paper` plus the flags that make the one change,
trained on the paper's 3 -> 4 UAV curriculum with the same number of episodes per stage and the
same training seed, then evaluated by `uavcr-train eval` on the same held-out episodes (the
evaluation seed domain, resumption off: the policy alone). The last row is our whole recipe
(the bundled model's, deploy/models/dgn/README.md) at the same budget. Nothing is typed by
hand: the table is what this run measured. A run of the variants that already finished under
--out is reused (delete its directory to train it again).
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

# name, what it changes, flags on top of --preset paper
VARIANTS = [
    ("paper", "the paper as it was: 8 s look-ahead, [lat, lon, hdg, spd], 128 wide, 8 heads", []),
    ("lookahead20", "look-ahead 20 s", ["--lookahead=20"]),
    ("relative", "our relative features", ["--features=relative"]),
    ("small", "our network: 64 wide, 4 heads of 16",
     ["--hidden=64", "--encoder-hidden=64", "--heads=4"]),
    ("ours", "all of ours (the bundled model's recipe)",
     ["--lookahead=20", "--features=relative", "--hidden=64", "--encoder-hidden=64",
      "--heads=4", "--lr=5e-4", "--train-every=2", "--learn-start=500",
      "--eps-decay-episodes=1000", "--bootstrap-unadvised=false"]),
]


def latest_version(root):
    versions = [int(v) for v in os.listdir(root) if v.isdigit()
                and os.path.isfile(os.path.join(root, v, "model.json"))]
    if not versions:
        raise SystemExit(f"ablation: no complete model version under {root}")
    return os.path.join(root, str(max(versions)))


def train(build, name, flags, per_stage, seed, out):
    run_dir = os.path.join(out, name)
    done = os.path.join(run_dir, "done.json")
    if os.path.isfile(done):
        with open(done) as f:
            return json.load(f)
    models = os.path.join(run_dir, "models")
    cmd = [os.path.join(build, "bin", "uavcr-train"), "train", "--preset=paper", *flags,
           f"--curriculum=3:{per_stage},4:{per_stage}", f"--seed={seed}",
           f"--out={os.path.join(run_dir, 'train')}", f"--model-root={models}",
           f"--name={name}", "--first-version=1"]
    print("ablation: " + " ".join(cmd[1:]), file=sys.stderr, flush=True)
    t0 = time.monotonic()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    result = {"model": latest_version(os.path.join(models, name)),
              "train_s": time.monotonic() - t0, "episodes": 2 * per_stage}
    with open(done, "w") as f:
        json.dump(result, f)
    return result


def evaluate(build, model, agents, episodes, seed):
    with tempfile.NamedTemporaryFile(suffix=".json", delete=False) as f:
        out = f.name
    cmd = [os.path.join(build, "bin", "uavcr-train"), "eval", f"--model={model}",
           f"--agents={agents}", f"--episodes={episodes}", f"--seed={seed}", "--resume=off",
           f"--json={out}"]
    print("ablation: " + " ".join(cmd[1:]), file=sys.stderr, flush=True)
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    with open(out) as f:
        data = json.load(f)
    os.unlink(out)
    return data["policies"]["dgn"]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--build", default="build")
    ap.add_argument("--out", default="ablation_out", help="runs, models and results")
    ap.add_argument("--episodes-per-stage", type=int, default=2500)
    ap.add_argument("--seed", type=int, default=1, help="training seed (same for all)")
    ap.add_argument("--eval-episodes", type=int, default=1000)
    ap.add_argument("--eval-seed", type=int, default=2026)
    ap.add_argument("--only", default="", help="comma-separated variant names")
    a = ap.parse_args()
    if a.episodes_per_stage < 1 or a.eval_episodes < 1:
        ap.error("--episodes-per-stage and --eval-episodes must be >= 1")
    wanted = [v for v in VARIANTS if not a.only or v[0] in a.only.split(",")]
    unknown = set(filter(None, a.only.split(","))) - {v[0] for v in VARIANTS}
    if unknown:
        ap.error(f"unknown variant(s) {sorted(unknown)}; known: {[v[0] for v in VARIANTS]}")
    os.makedirs(a.out, exist_ok=True)

    rows, measured = [], {}
    for name, what, flags in wanted:
        t = train(a.build, name, flags, a.episodes_per_stage, a.seed, a.out)
        figs = {n: evaluate(a.build, t["model"], n, a.eval_episodes, a.eval_seed) for n in (3, 4)}
        measured[name] = {"what": what, "flags": flags, **t, "eval": figs}
        rows.append(
            f"| {name} | {what} | {t['episodes']:,} | {t['train_s'] / 60:.1f} min "
            f"({t['episodes'] / t['train_s']:.1f}/s) | {figs[3]['solved_rate']:.3f} | "
            f"{figs[4]['solved_rate']:.3f} | {figs[4]['los_per_episode']:.3f} | "
            f"{figs[3]['nmac_episodes'] + figs[4]['nmac_episodes']} |")
    print("| variant | change from the paper | episodes | training | solved, 3 UAVs | "
          "solved, 4 UAVs | LoS / episode, 4 UAVs | NMAC episodes |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- |")
    print("\n".join(rows))
    with open(os.path.join(a.out, "ablation.json"), "w") as f:
        json.dump(measured, f, indent=1)


if __name__ == "__main__":
    main()
