"""Tuning one gain from Python: scipy's bounded scalar minimisation over ``Spec.set``.

The gain is the quadrotors' α₁ of the Slotine–Li formation law ((44) of the paper: the slope of
the position chain's sliding variable s = ė + α₁ e, 2 in the paper), written at
``templates.quadrotor.protocol.SlotineLiFormation.alpha_1``. The objective is the largest
formation error |ξ_i − ξ_id| of the five vehicles at the end of a run of T seconds (6 s by
default, about when the paper's formation is reached), from ``run.summary``. It has an interior
optimum: a larger α₁ makes the quadrotors' own errors at T smaller (their errors slide to zero
faster), but the AUV, which follows the quadrotors through the graph and is slower, is left
further behind by their faster transient, so its error at T grows; the largest of the five is
smallest where the two trends cross (α₁ ≈ 1.14 at T = 6 s, in the bracket [0.5, 3]). A run that
does not end ``ok`` scores a large penalty, so that the search moves away from it.

    python examples/python/tune_gain.py                          # alpha_1 in [0.5, 3], T = 6 s
    python examples/python/tune_gain.py --duration 4 --low 0.5 --high 2.5
    python examples/python/tune_gain.py --path templates.quadrotor.protocol.SlotineLiFormation.k_1 --low 0.5 --high 6

Prints the gain found, its objective and the objective at both ends of the bracket. Needs the
``cohort-sim`` package (``pip install ./python``) and scipy.
"""

from __future__ import annotations

import argparse
import pathlib
import sys
from dataclasses import dataclass

import scipy.optimize

import cohort

ROOT = pathlib.Path(__file__).resolve().parents[2]
PAPER = ROOT / "specs" / "paper_section5.ron"
GAIN = "templates.quadrotor.protocol.SlotineLiFormation.alpha_1"
#: The objective of a run that did not end `ok`: far above any formation error of a run that did.
PENALTY = 1e6


@dataclass
class Tuned:
    """What the search found."""

    gain: float
    objective: float
    at_low: float
    at_high: float
    converged: bool
    evaluations: int


def objective(spec: cohort.Spec, path: str, gain: float) -> float:
    """The largest final formation error of a run with the gain at `path` set to `gain`."""
    trial = spec.copy()
    trial.set(path, float(gain))
    run = cohort.run(trial, threads=1)
    if run.status != "ok":
        return PENALTY
    return max(agent["final_formation_error"] for agent in run.summary["summary"]["agents"])


def tune(spec: cohort.Spec, path: str, low: float, high: float, tolerance: float = 1e-3) -> Tuned:
    """Minimises the objective over [low, high] (scipy's bounded Brent method)."""
    found = scipy.optimize.minimize_scalar(
        lambda g: objective(spec, path, g), bounds=(low, high), method="bounded", options={"xatol": tolerance}
    )
    return Tuned(
        gain=float(found.x),
        objective=float(found.fun),
        at_low=objective(spec, path, low),
        at_high=objective(spec, path, high),
        converged=bool(found.success),
        evaluations=int(found.nfev),
    )


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--spec", type=pathlib.Path, default=PAPER, help="the spec (default: the paper's)")
    parser.add_argument("--path", default=GAIN, help=f"the gain's path (default: {GAIN})")
    parser.add_argument("--low", type=float, default=0.5, help="the bracket's lower end")
    parser.add_argument("--high", type=float, default=3.0, help="the bracket's upper end")
    parser.add_argument("--duration", type=float, default=6.0, help="T, the runs' duration (s)")
    parser.add_argument("--tolerance", type=float, default=1e-3, help="the gain's tolerance")
    args = parser.parse_args(argv)
    spec = cohort.load(args.spec)
    spec.set("time.duration", args.duration)
    t = tune(spec, args.path, args.low, args.high, args.tolerance)
    print(
        f"{args.path} = {t.gain:.4f}: largest formation error at t = {args.duration:g} s {t.objective:.5g} m "
        f"({t.at_low:.5g} m at {args.low:g}, {t.at_high:.5g} m at {args.high:g}); "
        f"{'converged' if t.converged else 'NOT converged'} after {t.evaluations} runs"
    )
    return 0 if t.converged else 1


if __name__ == "__main__":
    sys.exit(main())
