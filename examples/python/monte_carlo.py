"""A Monte Carlo sweep from Python: the distribution of one metric over perturbed paper runs.

Runs ``specs/sweeps/monte_carlo.ron`` (500 runs of the paper's scenario, every agent's initial
position perturbed by U(−0.5, 0.5) m per component) with ``cohort.sweep`` and draws a
histogram of a metric of its table (a column of ``runs.parquet``; by default the time after
which every formation error stays below 1 cm, ``formation_settle_0.01``). Only the runs that
ended ``ok`` with a value of the metric are counted (a run that never settles has none); the
figure's title says how many of the sweep's runs that is.

    python examples/python/monte_carlo.py mc.png                        # the 500 runs of 20 s
    python examples/python/monte_carlo.py mc.png --draws 20 --duration 2 \\
        --metric formation_final_error                                  # a short copy (the test's)

``--draws`` and ``--duration`` run a copy of the sweep file, edited as text (its base made
absolute, its number of draws changed, ``time.duration`` set). Needs the ``cohort-sim``
package (``pip install ./python``), matplotlib and numpy.
"""

from __future__ import annotations

import argparse
import pathlib
import re
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.figure  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import cohort  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[2]
SWEEP = ROOT / "specs" / "sweeps" / "monte_carlo.ron"


def sweep_text(file: pathlib.Path, draws: int | None, duration: float | None) -> str:
    """The sweep file's text with its base made absolute, and `draws` and `duration` written."""
    text = file.read_text()
    base = re.search(r'base:\s*"([^"]*)"', text)
    if base is None:
        raise SystemExit(f"{file}: no `base` found")
    absolute = (file.parent / base.group(1)).resolve()
    text = text[: base.start(1)] + str(absolute) + text[base.end(1) :]
    if draws is not None:
        text, n = re.subn(r"draws:\s*\d+", f"draws: {draws}", text)
        if n != 1:
            raise SystemExit(f"{file}: expected one `draws: N`, found {n}")
    if duration is not None:
        if re.search(r"\bset:", text):
            raise SystemExit(f"{file}: has a `set` already; write the duration there")
        text = text.replace("vary:", f'set: {{"time.duration": {duration!r}}},\n    vary:', 1)
    return text


def counted(rows: cohort.Table, metric: str) -> np.ndarray:
    """The metric's values of the runs that ended ok and have one."""
    values = rows.column(metric)
    ok = rows.column("status") == "ok"
    return values[ok & np.isfinite(values)]


def histogram(rows: cohort.Table, metric: str, bins: int) -> tuple[matplotlib.figure.Figure, np.ndarray]:
    """The histogram of a metric over the counted runs, and its counts."""
    values = counted(rows, metric)
    fig, ax = plt.subplots(figsize=(8, 5), layout="constrained")
    counts, _, _ = ax.hist(values, bins=bins, color="tab:blue", edgecolor="white")
    ax.set_xlabel(metric)
    ax.set_ylabel("runs")
    ax.set_title(f"{metric}: {len(values)} of {rows.num_rows} runs ok with a value")
    if len(values):
        ax.axvline(np.median(values), color="k", linestyle="--", label=f"median {np.median(values):.4g}")
        ax.legend()
    return fig, np.asarray(counts)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("png", type=pathlib.Path, help="the histogram to write")
    parser.add_argument("--sweep", type=pathlib.Path, default=SWEEP, help="the sweep file (default: monte_carlo.ron)")
    parser.add_argument("--draws", type=int, help="this many random draws instead of the file's")
    parser.add_argument("--duration", type=float, help="each run this long (s)")
    parser.add_argument("--metric", default="formation_settle_0.01", help="the column to draw")
    parser.add_argument("--bins", type=int, default=30)
    parser.add_argument("--threads", type=int, help="threads (default: every core)")
    args = parser.parse_args(argv)

    if args.draws is None and args.duration is None:
        rows = cohort.sweep(args.sweep, threads=args.threads)
    else:
        rows = cohort.sweep(sweep_text(args.sweep, args.draws, args.duration), threads=args.threads)
    if args.metric not in rows.columns:
        numeric = [c for c in rows.columns if rows.column(c).dtype.kind == "f"]
        raise SystemExit(f"no column `{args.metric}`; the numeric columns are {', '.join(numeric)}")
    fig, _ = histogram(rows, args.metric, args.bins)
    fig.savefig(args.png, dpi=100)
    plt.close(fig)
    values = counted(rows, args.metric)
    if len(values):
        print(
            f"wrote {args.png}: {args.metric} over {len(values)} of {rows.num_rows} runs: "
            f"mean {values.mean():.4g}, std {values.std():.3g}, median {np.median(values):.4g}, "
            f"range {values.min():.4g}–{values.max():.4g}"
        )
    else:
        print(f"wrote {args.png}: no run has a value of {args.metric}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
