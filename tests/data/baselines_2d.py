#!/usr/bin/env python3
"""Records the 2D baselines: for every shipped mission that plans in 2D
(frozen weather, one level), seeds 1-5 and the heuristics, the path (cells)
and metrics (and the last iteration's fates) that `wxplan plan MISSION --algo A --seed N --json` prints.

    python3 tests/data/baselines_2d.py WXPLAN_BINARY > tests/data/baselines_2d.json

tests/baselines_2d.rs recomputes every entry through the library and
compares exactly (paths equal, metrics to 1e-9)."""
import json
import subprocess
import sys

MISSIONS = ["classroom.toml", "kmg-dlc.toml", "jgn-foc.toml", "gfs-2011-01-15-china.toml"]
ALGOS = ["iiwd", "iiwd-paper", "aco", "ga", "qlearn"]
SEEDS = [1, 2, 3, 4, 5]


def main():
    exe = sys.argv[1]
    out = []
    for mission in MISSIONS:
        for algo in ALGOS:
            for seed in SEEDS:
                p = subprocess.run(
                    [exe, "plan", "missions/" + mission, "--algo", algo, "--seed", str(seed), "--json"],
                    capture_output=True, text=True)
                if not p.stdout.strip():
                    sys.exit(f"{mission} {algo} {seed}: {p.stderr}")
                r = json.loads(p.stdout)
                m = r["metrics"]
                out.append({
                    "mission": mission,
                    "algo": algo,
                    "seed": seed,
                    "feasible": r["feasible"],
                    "path": [[q["row"], q["col"]] for q in r["path"]],
                    "distance_km": m["distance_km"],
                    "flight_time_h": m["flight_time_h"],
                    "risk_degree": m["risk_degree"],
                    "iterations": r["iterations"],
                    "last_iteration": r["last_iteration"],
                })
                print(f"{mission} {algo} {seed}: {m['flight_time_h']}", file=sys.stderr)
    # One entry a line, so a diff shows which run changed.
    print("[\n" + ",\n".join(json.dumps(e) for e in out) + "\n]")


if __name__ == "__main__":
    main()
