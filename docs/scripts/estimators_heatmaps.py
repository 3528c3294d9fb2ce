"""Heat maps of the estimators study (specs/sweeps/estimators.ron) for docs/estimators.md.

    cohort sweep specs/sweeps/estimators.ron
    python3 docs/scripts/estimators_heatmaps.py runs/estimators docs/images/estimators_heatmaps.png

One panel per estimator (the paper's observer, the paper's observer fed by the bearing
predictor, the filter) and delay: the median over the cell's runs of the largest formation
error at 20 s, bearing noise down and bearing rate across, on one logarithmic colour scale;
a cell where every run diverged is grey and says so.
"""
import csv
import math
import sys
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
from matplotlib.colors import LogNorm

OBSERVER = "templates.*.observer"
DELAY = "topology.link.delay.Constant"
NOISE = "templates.*.edge_sensors[0].Noisy.noise[0].model.Direction.std_deg"
RATE = "templates.*.edge_sensors[0].Noisy.rate"


ESTIMATORS = ["paper's observer (16)-(20)", "paper's observer, predicted bearing", "SphericalKalman"]


def estimator(text):
    if "BearingPredictor" in text:
        return ESTIMATORS[1]
    return ESTIMATORS[0] if "RangeObserver" in text else ESTIMATORS[2]


def median(values):
    v = sorted(values)
    n = len(v)
    return v[n // 2] if n % 2 else 0.5 * (v[n // 2 - 1] + v[n // 2])


def main(folder, out):
    cells = defaultdict(list)
    for row in csv.DictReader(open(f"{folder}/runs.csv")):
        key = (estimator(row[OBSERVER]), float(row[DELAY]), float(row[NOISE]), float(row[RATE]))
        ok = row["status"] == "ok" and row["formation_final_error"] not in ("", "NaN")
        cells[key].append(float(row["formation_final_error"]) if ok else None)
    estimators = [e for e in ESTIMATORS if any(k[0] == e for k in cells)]
    delays = sorted({k[1] for k in cells})
    noises = sorted({k[2] for k in cells})
    rates = sorted({k[3] for k in cells})
    norm = LogNorm(vmin=1e-3, vmax=1e2)
    fig, axes = plt.subplots(
        len(estimators), len(delays), figsize=(4.4 * len(delays), 4.0 * len(estimators)), layout="constrained"
    )
    for a, name in enumerate(estimators):
        for d, delay in enumerate(delays):
            ax = axes[a][d]
            grid = [[math.nan] * len(rates) for _ in noises]
            for n, noise in enumerate(noises):
                for r, rate in enumerate(rates):
                    runs = cells[(name, delay, noise, rate)]
                    done = [v for v in runs if v is not None]
                    if done:
                        grid[n][r] = median(done)
                        label = f"{grid[n][r]:.2g}"
                        if len(done) < len(runs):
                            label += f"\n{len(runs) - len(done)}/{len(runs)} div."
                    else:
                        label = "diverges"
                    ax.text(r, n, label, ha="center", va="center", fontsize=8, color="white")
            ax.imshow(grid, norm=norm, cmap="viridis", origin="lower", aspect="auto")
            ax.set_facecolor("0.6")
            ax.set_xticks(range(len(rates)), [f"{r:g}" for r in rates])
            ax.set_yticks(range(len(noises)), [f"{n:g}°" for n in noises])
            ax.set_xlabel("bearing rate (Hz)")
            ax.set_ylabel("bearing noise")
            ax.set_title(f"{name}, {delay * 1000:g} ms", fontsize=10)
    fig.suptitle("Largest formation error at 20 s (m), median of the cell's runs")
    fig.colorbar(plt.cm.ScalarMappable(norm=norm, cmap="viridis"), ax=axes, shrink=0.8)
    fig.savefig(out, dpi=110, bbox_inches="tight")


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
