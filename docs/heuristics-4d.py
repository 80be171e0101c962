#!/usr/bin/env python3
"""Time and risk of every heuristic against the 4D/3D optimum (issue 20):
KMG-DLC and JGN-FOC on evolving weather, and KMG-DLC with the flight levels
of docs/evolve-study.md (4500-7500 m, climb 5 m/s, at most 4 changes), each
with the heuristics' goal term along the optimum's exact time bound
(`goal_bound = "time"`, the default) and along the least length to go
(`"length"`, no reading of the optimum's bound). Prints a Markdown table.

    cargo build --release && python3 docs/heuristics-4d.py [target/release/wxplan] [SEEDS]
"""
import json
import os
import re
import subprocess
import sys
import tempfile

EXE = sys.argv[1] if len(sys.argv) > 1 else "target/release/wxplan"
SEEDS = [int(s) for s in (sys.argv[2] if len(sys.argv) > 2 else "1,2,3").split(",")]
LEVELS = "levels_m = [4500.0, 5250.0, 6000.0, 6750.0, 7500.0]\nmax_level_changes = 4"


def variant(src, levels, bound):
    text = open(src).read()
    if levels:
        text = re.sub(r"(?m)^altitude_m = 6000\.0$", "altitude_m = 6000.0\n" + LEVELS, text)
        text = re.sub(r"(?m)^\[uav\]$", "[uav]\nclimb_rate_ms = 5.0", text)
    text = re.sub(r"(?m)^\[iiwd\]$", f'[iiwd]\ngoal_bound = "{bound}"', text)
    text += f'\n[aco]\ngoal_bound = "{bound}"\n\n[ga]\ngoal_bound = "{bound}"\n\n[planning]\nweather = "evolving"\n'
    return text


def plan(mission, algo, seed):
    p = subprocess.run([EXE, "plan", mission, "--algo", algo, "--seed", str(seed), "--json"],
                       capture_output=True, text=True)
    try:
        return json.loads(p.stdout)
    except ValueError:
        return {"error": p.stderr.strip()[:200]}


def main():
    print("| case | goal bound | algorithm | seeds | time h | risk | gap to optimum |")
    print("|---|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as tmp:
        for name, levels in [("kmg-dlc", False), ("jgn-foc", False), ("kmg-dlc", True)]:
            for bound in ["time", "length"]:
                path = os.path.join(tmp, f"{name}-{'levels' if levels else 'evolving'}-{bound}.toml")
                with open(path, "w") as f:
                    f.write(variant(os.path.join("missions", name + ".toml"), levels, bound))
                case = name + (" levels" if levels else " evolving")
                opt = plan(path, "optimal", 0)
                om = opt["metrics"]
                print(f"| {case} | {bound} | optimal | - | {om['flight_time_h']:.3f} | {om['risk_degree']:.3f} | 0 |", flush=True)
                for algo in ["iiwd", "iiwd-paper", "aco", "ga"]:
                    runs = [plan(path, algo, s) for s in SEEDS]
                    ok = [r["metrics"] for r in runs if r.get("feasible")]
                    seeds = ",".join(map(str, SEEDS))
                    if not ok:
                        print(f"| {case} | {bound} | {algo} | {seeds} | no path | - | - |", flush=True)
                        continue
                    times = " / ".join(f"{m['flight_time_h']:.3f}" for m in ok)
                    risks = " / ".join(f"{m['risk_degree']:.3f}" for m in ok)
                    gaps = " / ".join(f"{100 * (m['flight_time_h'] / om['flight_time_h'] - 1):+.2f}%" for m in ok)
                    miss = "" if len(ok) == len(runs) else f" ({len(runs) - len(ok)} without a path)"
                    print(f"| {case} | {bound} | {algo} | {seeds} | {times} | {risks} | {gaps}{miss} |", flush=True)


if __name__ == "__main__":
    main()
