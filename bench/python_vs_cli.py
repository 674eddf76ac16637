#!/usr/bin/env python3
"""The Python module beside the `screen` program (docs/benchmarks.md, "Python").

1. Screening: rules/benchmark.req (limit from itself) on 1 000 000 rows held in NumPy
   arrays, mountscreen.screen(rules, dict of arrays), against `screen RULES DATA
   --format json` scanning the same columns from a Parquet file (the process included,
   as a user runs it). Runs are interleaved; the best of each side is reported.
2. analyze: 10 000 setup dicts (the nominal setup with every mount stiffness and
   damping scaled at random) through mountscreen.analyze, against `screen analyze
   --json` run once per setup file (a process per setup, as a shell loop runs it) and
   against `screen generate`'s own rate for the same number of setups on one thread.

Usage: PYTHONPATH=build/release/python /usr/bin/python3 bench/python_vs_cli.py \\
           [--screen build/release/bin/screen] [--rows 1000000] [--setups 10000]
Say the machine load (uptime) beside the figures: wall times on a loaded machine are
not comparable.
"""

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
import tomllib
from pathlib import Path

import numpy as np

import mountscreen

ROOT = Path(__file__).resolve().parents[1]
NOMINAL = ROOT / "datasets" / "nominal.toml"
RULES = ROOT / "rules" / "benchmark.req"
COLUMNS = ["EA_CG_z", "Coupling_TX_RY", "VDV"]  # what rules/benchmark.req reads


def best_of(fn, repeat):
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def bench_screen(screen, rows, repeat, work):
    base = mountscreen.generate(NOMINAL, n=min(rows, 100000), seed=1)
    reps = -(-rows // len(base["VDV"]))
    arrays = {c: np.ascontiguousarray(np.tile(base[c], reps)[:rows]) for c in COLUMNS}
    parquet = work / "screen-columns.parquet"
    mountscreen.write(parquet, arrays)
    cmd = [screen, str(RULES), str(parquet), "--limit-from", str(RULES), "--format", "json"]

    def cli():
        return json.loads(subprocess.run(cmd, check=True, capture_output=True, text=True).stdout)

    def module():
        return mountscreen.screen(RULES, arrays, limit_from=RULES)

    def figures(result):  # all but the data's name and how its file was read
        return {k: v for k, v in result.items() if k not in ("dataset", "scan")}

    assert figures(cli()) == figures(module()), "the module's result differs from the CLI's"
    t_cli, t_py = [], []
    for _ in range(repeat):  # interleaved, so that a change of load hits both sides
        t_cli.append(best_of(cli, 1))
        t_py.append(best_of(module, 1))
    c, p = min(t_cli), min(t_py)
    print(f"load {os.getloadavg()[0]:.2f}; medians: CLI {sorted(t_cli)[len(t_cli) // 2] * 1e3:.1f} ms, "
          f"module {sorted(t_py)[len(t_py) // 2] * 1e3:.1f} ms")
    print(f"screen  {rows} rows: CLI (Parquet, process included) {c * 1e3:.1f} ms = {rows / c:,.0f} rows/s; "
          f"module (NumPy arrays) {p * 1e3:.1f} ms = {rows / p:,.0f} rows/s; module/CLI time {p / c:.3f}")


def setups(n):
    with open(NOMINAL, "rb") as f:
        nominal = tomllib.load(f)
    rng = np.random.default_rng(1)
    out = []
    for _ in range(n):
        s = json.loads(json.dumps(nominal))  # a deep copy
        for m in s["mount"]:
            m["stiffness"] = [k * f for k, f in zip(m["stiffness"], rng.uniform(0.5, 1.5, 3))]
            m["damping"] = [c * f for c, f in zip(m["damping"], rng.uniform(0.5, 1.5, 3))]
        out.append(s)
    return out


def to_toml(setup):
    lines = []
    for table in ("powertrain", "excitation"):
        lines.append(f"[{table}]")
        lines += [f"{k} = {json.dumps(v)}" for k, v in setup[table].items()]
    for m in setup["mount"]:
        lines.append("[[mount]]")
        lines += [f"{k} = {json.dumps(v)}" for k, v in m.items()]
    return "\n".join(lines) + "\n"


def bench_analyze(screen, n, cli_n, work):
    dicts = setups(n)
    t0 = time.perf_counter()
    results = [mountscreen.analyze(s) for s in dicts]
    t_py = time.perf_counter() - t0
    assert all(r["status"] == "ok" for r in results)

    files = []
    for i, s in enumerate(dicts[:cli_n]):
        path = work / f"setup-{i}.toml"
        path.write_text(to_toml(s))
        files.append(path)
    t0 = time.perf_counter()
    for i, path in enumerate(files):
        out = json.loads(subprocess.run([screen, "analyze", "--json", str(path)], check=True,
                                        capture_output=True, text=True).stdout)
        if i < 3:
            assert out["VDV"] == results[i]["VDV"], "the module's analysis differs from the CLI's"
    t_cli = time.perf_counter() - t0

    g = subprocess.run([screen, "generate", str(NOMINAL), "-n", str(n), "--threads", "1", "-o",
                        str(work / "gen.parquet")], check=True, capture_output=True, text=True).stdout
    gen_rate = next(line.split()[-2] for line in g.splitlines() if "setups/s" in line)
    print(f"analyze {n} setup dicts: module {n / t_py:,.0f} setups/s; CLI `screen analyze --json` "
          f"per file {cli_n / t_cli:,.0f} setups/s (ratio {(n / t_py) / (cli_n / t_cli):.1f}); "
          f"`screen generate --threads 1` {float(gen_rate):,.0f} setups/s")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--screen", default=str(ROOT / "build" / "release" / "bin" / "screen"))
    ap.add_argument("--rows", type=int, default=1_000_000)
    ap.add_argument("--setups", type=int, default=10_000)
    ap.add_argument("--cli-setups", type=int, default=300, help="setup files run through the CLI")
    ap.add_argument("--repeat", type=int, default=7)
    args = ap.parse_args()
    print(f"load: {os.getloadavg()[0]:.2f} (1 min), CPUs {os.cpu_count()}", file=sys.stderr)
    with tempfile.TemporaryDirectory() as d:
        bench_screen(args.screen, args.rows, args.repeat, Path(d))
        bench_analyze(args.screen, args.setups, args.cli_setups, Path(d))


if __name__ == "__main__":
    main()
