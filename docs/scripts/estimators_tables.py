"""The tables of docs/estimators.md from the estimators study (specs/sweeps/estimators.ron).

    cohort sweep specs/sweeps/estimators.ron
    python3 docs/scripts/estimators_tables.py runs/estimators

Prints, in Markdown: for each estimator how many runs complete, the median over a cell's runs of
the largest formation error at 20 s (noise down, rate across) for each delay, and for the filter
the mean over the other two factors of each factor's levels (arithmetic and geometric).
"""
import csv
import math
import sys
from collections import defaultdict

from estimators_heatmaps import DELAY, ESTIMATORS, NOISE, OBSERVER, RATE, estimator, median


def cell_label(runs):
    done = [v for v in runs if v is not None]
    if not done:
        return f"{len(runs)}/{len(runs)} div."
    label = f"{median(done):.2g}"
    if len(done) < len(runs):
        label += f" ({len(runs) - len(done)}/{len(runs)} div.)"
    return label


def main(folder):
    cells = defaultdict(list)
    for row in csv.DictReader(open(f"{folder}/runs.csv")):
        key = (estimator(row[OBSERVER]), float(row[DELAY]), float(row[NOISE]), float(row[RATE]))
        ok = row["status"] == "ok" and row["formation_final_error"] not in ("", "NaN")
        cells[key].append(float(row["formation_final_error"]) if ok else None)
    delays = sorted({k[1] for k in cells})
    noises = sorted({k[2] for k in cells})
    rates = sorted({k[3] for k in cells})
    for name in ESTIMATORS:
        runs = [v for k, vs in cells.items() if k[0] == name for v in vs]
        done = [v for v in runs if v is not None]
        print(f"**{name}: {len(done)} of {len(runs)} complete**", end="")
        print(f", within {min(done):.2g} m at best.\n" if done else ".\n")
        for delay in delays:
            print(f"| noise \\ rate, {delay * 1000:g} ms | " + " | ".join(f"{r:g} Hz" for r in rates) + " |")
            print("|---|" + "---|" * len(rates))
            for noise in noises:
                row = [cell_label(cells[(name, delay, noise, rate)]) for rate in rates]
                print(f"| {noise:g}° | " + " | ".join(row) + " |")
            print()
    name = ESTIMATORS[2]
    print(f"The trends of {name} (runs that complete):\n")
    print("| factor | values | mean | geometric mean |")
    print("|---|---|---|---|")
    for label, index, levels, unit in [("noise", 2, noises, "°"), ("rate", 3, rates, " Hz"), ("delay", 1, delays, " s")]:
        means, geos = [], []
        for level in levels:
            done = [v for k, vs in cells.items() if k[0] == name and k[index] == level for v in vs if v is not None]
            means.append(f"{sum(done) / len(done):.3g}")
            geos.append(f"{math.exp(sum(math.log(v) for v in done) / len(done)):.3g}")
        print(f"| {label} | {' / '.join(f'{l:g}{unit}' for l in levels)} | {' / '.join(means)} m | {' / '.join(geos)} m |")


if __name__ == "__main__":
    main(sys.argv[1])
