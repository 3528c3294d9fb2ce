"""cohort.envs.ParallelEnv: a PettingZoo parallel environment of the paper's scenario."""

import numpy as np
import pytest
from pettingzoo.test import parallel_api_test

import cohort
from cohort.envs import ParallelEnv
from conftest import PAPER, paper_with_command_offsets


def test_the_default_environment_passes_pettingzoos_api_test():
    env = ParallelEnv(paper_with_command_offsets(2.0), control_period=0.05)
    assert env.possible_agents == ["uav1", "uav2", "uav3", "uav4", "auv5"]
    # 12 body numbers and one range estimate per edge slot (uav2 receives from three)
    assert env.observation_space("uav2").shape == (15,)
    assert env.action_space("uav2").shape == (3,)
    parallel_api_test(env, num_cycles=50)


def test_zero_actions_are_the_papers_run_and_rewards_are_minus_the_formation_errors():
    env = ParallelEnv(paper_with_command_offsets(1.0), control_period=0.1)
    obs, _ = env.reset()
    # uav1 receives from the reference alone: 12 body numbers and one range slot
    assert obs["uav1"].shape == (13,)
    assert np.array_equal(obs["uav1"][:3], env.sim.observe("uav1")["body.position"])
    paper = cohort.Simulation(cohort.load(PAPER))
    for k in range(1, 11):
        obs, rewards, term, trunc, infos = env.step({a: np.zeros(3) for a in env.agents})
        paper.advance(round(0.1 * k, 10))
    assert all(trunc.values()) and not any(term.values()) and env.agents == []
    assert np.array_equal(env.sim.state(), paper.state()), "a zero offset changes no bit"
    e = env.sim.formation_errors()
    for i, a in enumerate(env.possible_agents):
        assert rewards[a] == pytest.approx(-np.linalg.norm(e[i]), abs=1e-15)
        assert np.array_equal(obs[a][:3], env.sim.observe(a)["body.position"])


def test_an_episode_is_determined_by_its_seed_and_actions():
    def episode(seed: int) -> list[np.ndarray]:
        env = ParallelEnv(paper_with_command_offsets(0.6), control_period=0.1)
        obs, _ = env.reset(seed=seed)
        rng = np.random.default_rng(seed)
        seen = []
        while env.agents:
            actions = {a: rng.uniform(-1, 1, 3) for a in env.agents}
            obs, rewards, *_ = env.step(actions)
            seen += [obs[a] for a in sorted(obs)] + [np.array([rewards[a] for a in sorted(rewards)])]
        return seen

    first, again = episode(7), episode(7)
    assert len(first) == 6 * 6
    assert all(np.array_equal(x, y) for x, y in zip(first, again)), "the same seed, the same bits"
    assert not all(np.array_equal(x, y) for x, y in zip(first, episode(8))), "actions move the run"


def test_a_spec_without_the_action_input_says_what_to_add():
    with pytest.raises(ValueError, match=r"agent `uav1` has no external input `command_offset`.*CommandOffset"):
        ParallelEnv(PAPER, control_period=0.1)
