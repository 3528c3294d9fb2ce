"""`Spec.sensitivity`: exact derivatives from one run over dual numbers, as `cohort
sensitivity` computes them; `sweep(lanes=...)` chooses the lanes and keeps every row's bits."""

import pyarrow
import pytest

import cohort
from conftest import PAPER, ROOT

CHAINS = ROOT / "specs" / "integrator_chains.ron"
ALPHA = "templates.chain.protocol.GeneralizedSlotineLi.alpha[0]"


def test_derivatives_agree_with_central_differences_on_the_chains():
    spec = cohort.load(CHAINS)
    wrt = [ALPHA, "agents[c0].initial.position[0]"]
    s = spec.sensitivity(wrt, check=True)
    assert s["metric"] == "formation_integrated_error"
    assert s["value"] > 0.0
    assert list(s["derivatives"]) == wrt
    for path in wrt:
        exact, central = s["derivatives"][path], s["finite_differences"][path]
        assert abs(exact) > 1e-3
        assert abs(exact - central) <= 1e-6 * abs(central), (path, exact, central)


def test_a_step_like_metric_and_a_plain_number_raise_spec_errors():
    spec = cohort.load(CHAINS)
    with pytest.raises(cohort.SpecError, match="settle time"):
        spec.sensitivity([ALPHA], of="formation_settle_0.01")
    with pytest.raises(cohort.SpecError, match="not a number cohort can differentiate"):
        spec.sensitivity(["templates.chain.plant.IntegratorChain.order"])
    with pytest.raises(cohort.PathError, match="alpha_9|names its type knows"):
        cohort.load(PAPER).sensitivity(["templates.quadrotor.protocol.SlotineLiFormation.alpha_9"])


SWEEP = """(
    base: "{base}",
    seed: 5,
    set: {{"time.duration": 0.5}},
    vary: [Random(draws: 5, per: {{"agents[*].initial.position": Offset(Uniform(-0.3, 0.3))}})],
)
"""


def test_sweep_lanes_one_and_four_give_the_same_rows():
    text = SWEEP.format(base=PAPER)
    one = pyarrow.table(cohort.sweep(text, threads=1, lanes=1))
    four = pyarrow.table(cohort.sweep(text, threads=1, lanes=4))
    drop = lambda t: t.drop_columns([c for c in t.column_names if c in ("wall_time_s", "simulate_time_s")])
    assert drop(one).equals(drop(four))
    assert one.num_rows == 5
    with pytest.raises(ValueError, match="1 .* or 4"):
        cohort.sweep(text, lanes=3)
