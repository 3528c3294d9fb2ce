"""Fig. 5 of the paper from Python: the configuration errors of the five vehicles over time.

Runs the paper's scenario (``specs/paper_section5.ron``) with ``cohort.run`` and draws, as the
paper's Fig. 5 does, the position errors ξ_i − ξ_id (x, y, z; left) and the attitude errors
η_i − η_id (roll, pitch, yaw, each wrapped to (−π, π]; right) of every vehicle against time,
one line per vehicle, from the columns of ``run.agents`` (``formation_error_x``, ...,
``phi`` − ``phi_d``, ...). The topology switches (every 5 s) are dashed grey lines.

    python examples/python/fig5.py fig5.png                  # the paper's 20 s
    python examples/python/fig5.py fig5.png --duration 2     # a short run (the test's)

Needs the ``cohort-sim`` package (``pip install ./python``), matplotlib and numpy.
"""

from __future__ import annotations

import argparse
import pathlib
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.figure  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import cohort  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[2]
PAPER = ROOT / "specs" / "paper_section5.ron"

#: (column, axis label) of the left panels: the position errors ξ_i − ξ_id.
POSITION = [
    ("formation_error_x", "x_i − x_id (m)"),
    ("formation_error_y", "y_i − y_id (m)"),
    ("formation_error_z", "z_i − z_id (m)"),
]
#: (angle, desired angle, axis label) of the right panels: the attitude errors η_i − η_id.
ATTITUDE = [
    ("phi", "phi_d", "φ_i − φ_id (rad)"),
    ("theta", "theta_d", "θ_i − θ_id (rad)"),
    ("psi", "psi_d", "ψ_i − ψ_id (rad)"),
]


def wrapped(angle: np.ndarray) -> np.ndarray:
    """An angle difference in (−π, π]."""
    return -np.remainder(-angle + np.pi, 2 * np.pi) + np.pi


def series(run: cohort.Run) -> dict[str, dict[str, np.ndarray]]:
    """Per agent (in the table's order): its times and the six plotted errors."""
    agents = run.agents
    names = agents.column("agent")
    t = agents.column("t")
    columns = {c: agents.column(c) for c in agents.columns}
    out: dict[str, dict[str, np.ndarray]] = {}
    for name in dict.fromkeys(names):
        rows = names == name
        one = {"t": t[rows]}
        for column, _ in POSITION:
            one[column] = columns[column][rows]
        for angle, desired, _ in ATTITUDE:
            one[angle] = wrapped(columns[angle][rows] - columns[desired][rows])
        out[str(name)] = one
    return out


def switch_times(run: cohort.Run) -> list[float]:
    """The times at which the graph changes (from the `graph` column)."""
    agents = run.agents
    names = agents.column("agent")
    first = names == names[0]
    t = agents.column("t")[first]
    graph = agents.column("graph")[first]
    return [float(t[k]) for k in range(1, len(t)) if graph[k] != graph[k - 1]]


def figure(run: cohort.Run) -> matplotlib.figure.Figure:
    """Fig. 5: three panels of position errors (left), three of attitude errors (right)."""
    data = series(run)
    switches = switch_times(run)
    fig, axes = plt.subplots(3, 2, figsize=(12, 8), sharex=True, layout="constrained")
    panels = [(axes[r][0], column, label) for r, (column, label) in enumerate(POSITION)]
    panels += [(axes[r][1], angle, label) for r, (angle, _, label) in enumerate(ATTITUDE)]
    for ax, key, label in panels:
        for name, one in data.items():
            ax.plot(one["t"], one[key], label=name, linewidth=1.2)
        for s in switches:
            ax.axvline(s, color="0.6", linestyle="--", linewidth=0.8, gid="switch")
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
    axes[0][0].set_title("Position errors")
    axes[0][1].set_title("Attitude errors")
    axes[2][0].set_xlabel("t (s)")
    axes[2][1].set_xlabel("t (s)")
    axes[0][1].legend(loc="upper right", fontsize="small")
    fig.suptitle(f"{run.summary['summary']['name']}: configuration errors (the paper's Fig. 5)")
    return fig


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("png", type=pathlib.Path, help="the figure to write")
    parser.add_argument("--spec", type=pathlib.Path, default=PAPER, help="the spec (default: the paper's)")
    parser.add_argument("--duration", type=float, help="run this long (s) instead of the spec's duration")
    args = parser.parse_args(argv)
    spec = cohort.load(args.spec)
    if args.duration is not None:
        spec.set("time.duration", args.duration)
    run = cohort.run(spec)
    if run.status != "ok":
        print(f"the run ended {run.status}: {run.error}", file=sys.stderr)
    fig = figure(run)
    fig.savefig(args.png, dpi=100)
    plt.close(fig)
    final = {name: np.hypot.reduce([one[c][-1] for c, _ in POSITION]) for name, one in series(run).items()}
    print(f"wrote {args.png}; final |ξ_i − ξ_id|: " + ", ".join(f"{n} {e:.3g} m" for n, e in final.items()))
    return 0 if run.status == "ok" else 1


if __name__ == "__main__":
    sys.exit(main())
