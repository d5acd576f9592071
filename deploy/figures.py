#!/usr/bin/env python3
"""Measures the README's result tables with the built binaries and prints them as Markdown.

  python3 deploy/figures.py [--build DIR] [--episodes N] [--seed S] [--json OUT]
  python3 deploy/figures.py --update-model-json   re-measure every bundled model.json's
                                                  `evaluation` (same policies, sizes, seeds)

Every figure comes from `uavcr-train eval` on held-out (evaluation-domain) seeds, so the
tables in the README are reproduced by running this once; nothing here is typed by hand.
Policies that the eval reports with a "+shield" twin get both rows.
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile

MODELS = [4, 8, 12, 14]  # the last of each bundled run, and 12: that run before its teacher
SERVED = 14


def action_set(models, version):
    """The action set a version was trained with (its recorded hyper-parameter)."""
    with open(os.path.join(models, str(version), "model.json")) as f:
        info = json.load(f)
    for h in info.get("training", {}).get("hyperparameters", []):
        if h.startswith("action-set="):
            return h.split("=", 1)[1]
    return "paper"


def run_eval(build, model, agents, episodes, seed, non_cooperative=0, extra=(),
             domain="evaluate", stage=""):
    """A stage (curriculum grammar) replaces agents, episodes and non_cooperative."""
    with tempfile.NamedTemporaryFile(suffix=".json", delete=False) as f:
        out = f.name
    scenarios = (["--stage", stage] if stage else
                 ["--agents", str(agents), "--episodes", str(episodes),
                  "--non-cooperative", str(non_cooperative)])
    cmd = [os.path.join(build, "bin", "uavcr-train"), "eval", "--model", model, *scenarios,
           "--seed", str(seed), "--domain", domain, "--json", out,
           # The method's figures: the policies alone (README "Routes and resumption" has
           # theirs with resumption).
           "--resume", "off", *extra]
    print("figures: " + " ".join(cmd[1:]), file=sys.stderr)
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    with open(out) as f:
        data = json.load(f)
    os.unlink(out)
    return data["policies"]


def solved_cell(p):
    cell = f"{p['solved_rate']:.3f}"
    if p["nmac_episodes"]:
        cell += f" ({p['nmac_episodes']})"
    return cell


def detail_row(agents, name, p):
    return (f"| {agents} | {name} | {p['solved_rate']:.3f} | {p['los_per_episode']:.3f} | "
            f"{p['los_steps_per_episode']:.2f} | {p['nmac_episodes']} | "
            f"{p['mean_abs_deviation_deg']:.1f}° |")


FIGURE_KEYS = ("solved_rate", "los_per_episode", "los_steps_per_episode", "nmac_episodes",
               "mean_abs_deviation_deg")


def update_model_json(build, models):
    """Re-measures each version's recorded evaluation with today's accounting, in place."""
    for entry in sorted(os.listdir(models), key=lambda n: (len(n), n)):
        path = os.path.join(models, entry, "model.json")
        if not entry.isdigit() or not os.path.isfile(path):
            continue
        with open(path) as f:
            info = json.load(f)
        cache = {}
        for fig in info.get("evaluation", []):
            # Files from before the validation domain hold evaluation-domain figures; a
            # mixed set names the stage it drew.
            domain = fig.get("domain") or "evaluate"
            stage = fig.get("stage", "")
            key = (fig["agents"], fig["episodes"], int(fig["seed"]), fig.get("non_cooperative", 0))
            if (key, domain, stage) not in cache:
                cache[(key, domain, stage)] = run_eval(build, os.path.dirname(path), *key,
                                                       domain=domain, stage=stage)
            measured = cache[(key, domain, stage)][fig["policy"]]
            for k in FIGURE_KEYS:
                fig[k] = measured[k]
        with open(path, "w") as f:
            json.dump(info, f, indent=1)
            f.write("\n")
        print(f"figures: updated {path}", file=sys.stderr)


def compared_row(a, model, agents, non_cooperative=0):
    """Every compared version's dgn figures, and the baselines once per action set (they fly
    the set of the model they are evaluated beside)."""
    dgn, baselines, none = {}, {}, {}
    sets = {v: action_set(a.models, v) for v in MODELS}
    for v in MODELS:
        pol = run_eval(a.build, model(v), agents, a.episodes, a.seed,
                       non_cooperative=non_cooperative)
        # The served version carries the baselines, with its action set; so does the last
        # version of the paper's set, which the paper's baselines fly.
        carries = v == SERVED or (sets[v] == "paper" and
                                  v == max(w for w in MODELS if sets[w] == "paper"))
        for name, p in pol.items():
            if name.startswith("dgn"):
                dgn[f"dgn v{v}" + name[3:]] = p
            elif name == "none":
                if v == SERVED:
                    none[name] = p
            elif carries:
                baselines[f"{name} [{sets[v]}]" if len(set(sets.values())) > 1 else name] = p
    return {**dgn, **baselines, **none}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--build", default="build")
    ap.add_argument("--models", default="deploy/models/dgn")
    ap.add_argument("--episodes", type=int, default=1000)
    ap.add_argument("--seed", type=int, default=2026)
    ap.add_argument("--json", help="also write every measured figure here")
    ap.add_argument("--update-model-json", action="store_true",
                    help="re-measure the bundled model.json evaluations instead")
    a = ap.parse_args()
    if a.update_model_json:
        update_model_json(a.build, a.models)
        return
    model = lambda v: os.path.join(a.models, str(v))
    measured = {}

    # 1. The paper's sizes in detail, version 2 (the paper's curriculum) and the baselines.
    lines = ["| UAVs | policy | solved rate | LoS / episode | LoS steps / episode | "
             "NMAC episodes | mean abs deviation |", "| --- | --- | --- | --- | --- | --- | --- |"]
    for agents in (3, 4):
        pol = run_eval(a.build, model(2), agents, a.episodes, a.seed,
                       extra=("--baseline-lookahead", "8"))
        measured[f"detail/{agents}"] = pol
        for name, p in pol.items():
            label = "**dgn** (v2)" if name == "dgn" else name.replace("_la8s", " @8s")
            lines.append(detail_row(agents, label, p))
    print("\n".join(lines) + "\n")

    # 2. 2 to 10 UAVs, solved rate, every compared version.
    sizes = range(2, 11)
    per_size = {}
    for agents in sizes:
        row = compared_row(a, model, agents)
        per_size[agents] = row
        measured[f"sizes/{agents}"] = row
    cols = list(per_size[2].keys())
    lines = ["| UAVs | " + " | ".join(cols) + " |", "| --- |" + " --- |" * len(cols)]
    for agents in sizes:
        lines.append(f"| {agents} | " + " | ".join(solved_cell(per_size[agents][c]) for c in cols)
                     + " |")
    print("\n".join(lines) + "\n")

    # 3. One non-cooperative UAV.
    lines = None
    for agents in (4, 6):
        row = compared_row(a, model, agents, non_cooperative=1)
        measured[f"noncoop/{agents}"] = row
        if lines is None:
            lines = ["| UAVs | " + " | ".join(row) + " |", "| --- |" + " --- |" * len(row)]
        lines.append(f"| {agents}, 1 non-cooperative | " +
                     " | ".join(solved_cell(p) for p in row.values()) + " |")
    print("\n".join(lines) + "\n")

    if a.json:
        with open(a.json, "w") as f:
            json.dump(measured, f, indent=1)


if __name__ == "__main__":
    main()
