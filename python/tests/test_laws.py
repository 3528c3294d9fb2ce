"""A law written in Python (`@cohort.protocol`): called every period for all its agents, held
in between, equal to its Rust counterpart to the bit, and its exceptions reach the caller."""

import json
import os
import pathlib
import subprocess
import traceback

import numpy as np
import pytest

import cohort
from conftest import ROOT

DIGITAL = ROOT / "specs" / "digital_consensus.ron"
EXTERNAL = 'sensors: [{"External": (signal: "chain_input", initial: [0.0, 0.0], record: false)}],'
GAIN, PERIOD = 2.0, 0.1


def digital_with(law: str) -> cohort.Spec:
    """specs/digital_consensus.ron with the Python law `law` in place of the External inputs."""
    text = DIGITAL.read_text()
    assert EXTERNAL in text
    return cohort.load(text=text.replace(EXTERNAL, f'protocol: {{"PythonLaw": (law: "{law}")}},'), name="digital")


@cohort.protocol(name="consensus", reads=["chain_state"], writes=["chain_input"], period=PERIOD)
def consensus(t, signals):
    """u_i = −g Σ_j a_ij (x_i − x_j), summed in the order the Rust law sums."""
    x, a = signals["chain_state"], signals["adjacency"]
    u = np.zeros_like(x)
    for i in range(len(x)):
        for j in range(len(x)):
            if a[i, j] != 0.0:
                u[i] -= GAIN * a[i, j] * (x[i] - x[j])
    return {"chain_input": u}


def rust_counterpart() -> list[float]:
    """The final state of examples/sampled_law.rs: the same law written in Rust."""
    target = pathlib.Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
    exe = target / "release" / "examples" / "sampled_law"
    if not exe.is_file():
        pytest.fail(f"no {exe}: `cargo build --release --example sampled_law` (cargo test builds it)")
    out = subprocess.run([str(exe), str(DIGITAL), str(GAIN), str(PERIOD)], capture_output=True, text=True,
                         cwd=ROOT, timeout=120, check=True)
    return json.loads(out.stdout)["x"]


def test_a_python_law_equals_its_rust_counterpart_to_the_bit():
    sim = cohort.Simulation(digital_with("consensus"))
    assert sim.advance(3.0) == "ok"
    assert consensus.agents == ["a", "b", "c"]
    assert sim.state().tolist() == rust_counterpart()


def test_a_held_law_gives_the_exact_discrete_solution():
    # u held on [t_k, t_k + T) integrates exactly: x(t_(k+1)) = (I − g T L) x(t_k), L of the ring
    run = cohort.run(digital_with("consensus"))
    assert run.status == "ok"
    table = run.agents.to_polars()
    L = np.array([[1.0, 0.0, -1.0], [-1.0, 1.0, 0.0], [0.0, -1.0, 1.0]])  # a ← c, b ← a, c ← b
    M = np.eye(3) - GAIN * PERIOD * L
    x0 = np.array([[2.0, 0.0], [-1.0, 1.5], [0.5, -3.0]])
    for k in (0, 1, 7, 30):
        at = table.filter(np.isclose(table["t"].to_numpy(), k * PERIOD)).sort("agent")
        x = np.column_stack([at["x"].to_numpy(), at["y"].to_numpy()])
        expected = np.linalg.matrix_power(M, k) @ x0
        assert np.abs(x - expected).max() < 1e-12, f"t = {k * PERIOD}"
    # the inputs recorded at t_k are those just set: u(0) = −g L x(0)
    first = table.filter(table["t"] == 0.0).sort("agent")
    assert np.abs(first["u0"].to_numpy() - (-GAIN * L @ x0)[:, 0]).max() < 1e-15


def test_python_and_rust_laws_mix_in_one_spec():
    # a follows c with the Python law; b and c run the generalized Slotine-Li law (Rust, m = 1)
    text = DIGITAL.read_text().replace(
        EXTERNAL, 'protocol: {"GeneralizedSlotineLi": (alpha: [1.0])},')
    a_line = '(name: "a", template: "integrator", initial: (position: (2.0, 0.0, 0.0))),'
    assert a_line in text
    text = text.replace(a_line, a_line.replace("initial:", 'protocol: {"PythonLaw": (law: "consensus")}, initial:'))
    run = cohort.run(cohort.load(text=text))
    assert consensus.agents == ["a"]
    assert run.status == "ok"
    table = run.agents.to_polars()

    def at(t: float, agent: str, column: str) -> float:
        rows = table.filter(np.isclose(table["t"].to_numpy(), t) & (table["agent"] == agent).to_numpy())
        return rows[column][0]

    # a's input is held on [t_k, t_k + T): u_a(t) = −g (x_a(t_k) − x_c(t_k)) at every sample
    for t in (0.0, 0.05, 0.5, 0.55, 2.9, 2.95):
        t_k = np.floor(t / PERIOD + 1e-9) * PERIOD
        expected = -GAIN * (at(t_k, "a", "x") - at(t_k, "c", "x"))
        assert abs(at(t, "a", "u0") - expected) < 1e-15, t
    # and the three agree: the spread shrinks tenfold in 3 s
    def spread(t: float) -> float:
        xs = np.array([[at(t, a, "x"), at(t, a, "y")] for a in "abc"])
        return float(np.abs(xs - xs.mean(axis=0)).max())

    assert spread(3.0) < 0.1 * spread(0.0)


def test_an_exception_in_a_law_reaches_the_caller_with_its_traceback(tmp_path):
    @cohort.protocol(name="fails", reads=["chain_state"], writes=["chain_input"], period=PERIOD)
    def fails(t, signals):
        if t >= 0.5:
            raise ZeroDivisionError(f"the law gave up at t = {t}")
        return np.zeros_like(signals["chain_state"])

    for call in (lambda: cohort.run(digital_with("fails"), out=tmp_path / "run"),
                 lambda: cohort.Simulation(digital_with("fails")).advance(3.0)):
        with pytest.raises(ZeroDivisionError, match="gave up at t = 0.5") as caught:
            call()
        frames = [f.name for f in traceback.extract_tb(caught.value.__traceback__)]
        assert "fails" in frames, frames
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert summary["status"] == "failed" and "the sampled law `fails` failed" in summary["error"]
    assert summary["t_reached"] == 0.5


def test_a_law_that_returns_the_wrong_shape_or_is_unknown_is_refused():
    @cohort.protocol(name="wide", reads=["chain_state"], writes=["chain_input"], period=PERIOD)
    def wide(t, signals):
        return np.zeros((3, 5))

    with pytest.raises(cohort.RunError, match=r"returned `chain_input` of shape \[3, 5\]; .* shape \(3, 2\)"):
        cohort.run(digital_with("wide"))
    with pytest.raises(cohort.SpecError, match="no Python law is named `nobody`") as caught:
        cohort.Simulation(digital_with("nobody"))
    assert caught.value.line is not None
    with pytest.raises(cohort.RunError, match="reads `speed`, which agent `a` does not write"):
        cohort.protocol(name="blind", reads=["speed"], writes=["chain_input"], period=PERIOD)(wide)
        cohort.Simulation(digital_with("blind"))
    with pytest.raises(ValueError, match="period must be a positive"):
        cohort.protocol(name="never", reads=[], writes=["chain_input"], period=0.0)(wide)
