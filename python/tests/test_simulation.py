"""A run stepped from Python: chunks give the bits of one run, inputs are held, snapshots and
resets return the run where it was."""

import numpy as np
import pytest

import cohort
from conftest import PAPER, ROOT

DIGITAL = ROOT / "specs" / "digital_consensus.ron"


def paper(seconds: float) -> cohort.Spec:
    spec = cohort.load(PAPER)
    spec.set("time.duration", seconds)
    return spec


def test_stepping_in_chunks_gives_the_bits_of_one_run():
    spec = paper(1.0)
    one = cohort.Simulation(spec)
    assert one.advance(1.0) == "ok"
    chunked = cohort.Simulation(spec)
    for until in (0.1, 0.1, 0.25, 0.5, 0.731, 1.0):
        assert chunked.advance(until) == "ok"
    assert chunked.t == one.t == 1.0
    assert np.array_equal(chunked.state(), one.state()), "the same bits"
    # and the run's own table agrees with what the stepped run shows at its end
    run = cohort.run(spec).agents.to_polars()
    last = run.filter(run["t"] == 1.0).sort("agent")
    seen = one.observe()
    rows = [one.agents.index(a) for a in last["agent"]]
    assert np.abs(last["x"].to_numpy() - seen["body.position"][rows, 0]).max() < 1e-9


def test_observe_shows_each_agent_state_and_signals_by_name():
    sim = cohort.Simulation(paper(0.5))
    sim.advance(0.5)
    seen = sim.observe()
    n = len(sim.agents)
    assert sim.agents == ["uav1", "uav2", "uav3", "uav4", "auv5"]
    assert seen["body.position"].shape == (n, 3) and seen["body.rotation"].shape == (n, 3, 3)
    for r in seen["body.rotation"]:
        assert np.abs(r.T @ r - np.eye(3)).max() < 1e-12, "a rotation"
    one = sim.observe("uav2")
    assert np.array_equal(one["body.position"], seen["body.position"][1])
    assert one["body.rotation"].shape == (3, 3)
    assert one.keys() <= seen.keys()
    assert np.array_equal(one["virtual_acceleration"], seen["virtual_acceleration"][1])
    with pytest.raises(KeyError, match="no agent is named `uav9`; the agents are `uav1`"):
        sim.observe("uav9")
    edges = sim.observe_edges()
    assert len(edges["active"]) == len(sim.edges)
    assert edges["range_estimate"].shape[0] == len(sim.edges)


def test_an_input_set_is_held_until_set_again_and_a_reset_restores_it():
    # ẋ_a = u_a with u_a an `External` input: x_a(t) is exact under RK4 for u held
    sim = cohort.Simulation(DIGITAL)
    assert sim.inputs("a") == [("chain_input", 2)]
    x0 = sim.observe("a")["chain_state"].copy()
    sim.set_input("a", "chain_input", [1.0, -0.5])
    sim.advance(1.0)
    assert np.abs(sim.observe("a")["chain_state"] - (x0 + [1.0, -0.5])).max() < 1e-12
    sim.set_input("a", "chain_input", np.array([0.0, 2.0]))
    sim.advance(1.5)
    assert np.abs(sim.observe("a")["chain_state"] - (x0 + [1.0, 0.5])).max() < 1e-12
    with pytest.raises(ValueError, match="takes 2 numbers"):
        sim.set_input("a", "chain_input", [1.0])
    with pytest.raises(ValueError, match="has no external input `u`; it has `chain_input`"):
        sim.set_input("a", "u", [1.0, 2.0])
    sim.reset()
    assert sim.t == 0.0
    assert np.array_equal(sim.observe("a")["chain_state"], x0)
    assert np.array_equal(sim.observe("a")["chain_input"], [0.0, 0.0])


def test_a_snapshot_restored_goes_on_with_the_same_bits():
    sim = cohort.Simulation(paper(1.0))
    sim.advance(0.4)
    snap = sim.snapshot()
    assert snap.t == 0.4
    sim.advance(1.0)
    first = sim.state().copy()
    sim.restore(snap)
    assert sim.t == 0.4
    sim.advance(1.0)
    assert np.array_equal(sim.state(), first)
    other = cohort.Simulation(DIGITAL)
    with pytest.raises(cohort.RunError, match="not that of a run of this model"):
        other.restore(snap)


def test_a_run_that_leaves_its_bounds_reports_it_where_it_stops():
    spec = paper(5.0)
    # the leader circles at 10 m above the origin: uav3's slot lies beyond 11 m from it
    spec.set("bounds", "(position: 11.0)", raw=True)
    sim = cohort.Simulation(spec)
    assert sim.advance(2.0) == "ok"
    assert sim.advance(2.5) == "diverged"
    assert sim.t == 2.5, "it stays where it stopped"
    assert "beyond its bound" in sim.error and "`uav3`" in sim.error
    with pytest.raises(cohort.RunError, match="cannot go on"):
        sim.advance(5.0)
    sim.reset()
    assert sim.error is None and sim.advance(1.0) == "ok"
