#!/usr/bin/env python3
"""Statistical comparison of two reduced result trees (paper/results, `hardshock reduce`).

    /usr/bin/python3 scripts/compare_results.py OLD_RESULTS NEW_RESULTS [--limit Z]

For every scalar X of every analysis.json / summary.json the two trees share that has a
standard error (X_stderr) in both, prints z = (new - old) / sqrt(se_old^2 + se_new^2); then the
distribution of |z| and every scalar beyond --limit (default 4). Two ensembles of the same physics
(e.g. before and after a change that only moves round-off, so the trajectories differ) should give
|z| > 4 about once in 16,000 scalars; ensembles started from the same thermalized states are
correlated, so fewer. Exit status 1 if any |z| exceeds the limit. Booleans and strings that differ
are listed too (verdicts such as "unstable").
"""
from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path


def scalars(d: dict, prefix: str = "") -> dict:
    out = {}
    for k, v in d.items():
        if k in ("provenance", "analysis"):
            continue
        if isinstance(v, dict):
            out.update(scalars(v, prefix + k + "."))
        elif isinstance(v, (int, float, bool, str)):
            out[prefix + k] = v
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("old", type=Path)
    ap.add_argument("new", type=Path)
    ap.add_argument("--limit", type=float, default=4.0)
    a = ap.parse_args()
    zs, flips, beyond = [], [], []
    files = 0
    for f in sorted(a.old.rglob("*.json")):
        if f.name not in ("analysis.json", "summary.json"):
            continue
        g = a.new / f.relative_to(a.old)
        if not g.exists():
            continue
        files += 1
        so, sn = scalars(json.loads(f.read_text())), scalars(json.loads(g.read_text()))
        rel = str(f.relative_to(a.old))
        for k, vo in so.items():
            vn = sn.get(k)
            if vn is None or k.endswith("_stderr"):
                continue
            if isinstance(vo, (bool, str)):
                if vo != vn and "seconds" not in k:
                    flips.append(f"{rel}: {k} {vo} -> {vn}")
                continue
            eo, en = so.get(k + "_stderr"), sn.get(k + "_stderr")
            if not isinstance(eo, (int, float)) or not isinstance(en, (int, float)):
                continue
            if "seconds" in k or "per_second" in k:
                continue  # wall clock, not physics
            se = math.hypot(eo, en)
            if not (se > 0) or not all(map(math.isfinite, (vo, vn, se))):
                continue
            z = (vn - vo) / se
            zs.append(abs(z))
            if abs(z) > a.limit:
                beyond.append(f"{rel}: {k} {vo:.6g} -> {vn:.6g} (se {eo:.3g}, {en:.3g}; z = {z:+.2f})")
    zs.sort()
    n = len(zs)
    print(f"{files} files, {n} scalars with a standard error in both trees")
    if n:
        q = lambda p: zs[min(n - 1, int(p * n))]
        print(f"|z|: median {q(0.5):.2f}, 90% {q(0.9):.2f}, 99% {q(0.99):.2f}, max {zs[-1]:.2f}; "
              f"beyond 2: {sum(z > 2 for z in zs)} ({100 * sum(z > 2 for z in zs) / n:.1f}%, "
              f"4.6% for independent normal), beyond {a.limit:g}: {len(beyond)}")
    for line in beyond:
        print("  beyond:", line)
    for line in flips:
        print("  changed:", line)
    return 1 if beyond else 0


if __name__ == "__main__":
    sys.exit(main())
