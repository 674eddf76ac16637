#!/usr/bin/env python3
"""Usage: check_csv_pandas.py SCREEN OUTDIR FLAT_FIXTURE.parquet ROWS.jsonl

Runs `SCREEN convert FIXTURE OUT.csv` and reads OUT with pandas.read_csv as
docs/cli.md tells a user to: float_precision="round_trip" (pandas' default parser is
faster but can miss a double by one unit in the last place) and the nullable Int64
dtype for the integer columns (so that 64-bit values with NULLs keep every digit).
Then every value is checked against the fixture's rows as DuckDB dumped them
(ROWS.jsonl, tests/data/parquet): doubles bit for bit, FLOAT columns as float32,
integers exactly, booleans, strings; NULL, and the empty string, as NaN/<NA> (pandas
reads both so). With pandas' defaults every double is still within a relative 1e-15
(a few units in the last place).
"""
import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd


def main() -> int:
    screen, outdir, fixture, rows_file = sys.argv[1:5]
    out = Path(outdir) / (Path(fixture).stem + ".pandas.csv")
    out.parent.mkdir(parents=True, exist_ok=True)
    subprocess.run([screen, "convert", fixture, str(out)], check=True, stderr=subprocess.DEVNULL)
    want = [json.loads(line) for line in Path(rows_file).read_text(encoding="utf-8").splitlines()]
    ints = [k for k, v in want[0].items() if k.startswith("c_int")]
    got = pd.read_csv(out, dtype={k: "Int64" for k in ints}, float_precision="round_trip")
    fast = pd.read_csv(out)
    problems = []
    if list(got.columns) != list(want[0].keys()):
        problems.append(f"columns {list(got.columns)} != {list(want[0].keys())}")
    if len(got) != len(want):
        problems.append(f"{len(got)} rows != {len(want)}")
    for r, row in enumerate(want[: len(got)]):
        for k, w in row.items():
            g = got.at[r, k]
            missing = g is pd.NA or (isinstance(g, float) and math.isnan(g))
            if w is None or w == "":
                ok = missing
            elif k == "c_double":
                ok = not missing and np.float64(g).tobytes() == np.float64(w).tobytes()
                f = fast.at[r, k]
                if ok and not (f == w or abs(f - w) <= 1e-15 * abs(w)):
                    ok = False
                    g = f"{f!r} (pandas' default parser)"
            elif k == "c_float":
                ok = not missing and np.float32(g) == np.float32(w)
            elif k in ints:
                ok = not missing and int(g) == int(w)
            elif k == "c_bool":
                ok = not missing and bool(g) == w
            else:
                ok = not missing and g == w
            if not ok and len(problems) < 10:
                problems.append(f"row {r} {k}: {g!r} != {w!r}")
    if problems:
        print(f"FAIL {out.name}\n  " + "\n  ".join(problems))
        return 1
    print(f"ok   {out.name}: pandas {pd.__version__} reads all {len(want)} rows as the fixture holds them")
    return 0


if __name__ == "__main__":
    sys.exit(main())
