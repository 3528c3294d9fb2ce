"""A PettingZoo ``ParallelEnv`` of a spec: one agent per vehicle, stepped every
``control_period`` seconds of a ``cohort.Simulation``.

``ParallelEnv(spec, control_period)`` is a working environment when the spec's agents have the
input the actions set (by default ``command_offset``: an ``External`` sensor of that signal
and the formation law wrapped in ``CommandOffset``, so that an action is an offset δ_i, m/s²,
added to the law's command ν_i; a residual policy on top of the paper's law). The defaults:

- observation: the vehicle's true body state (position, velocity, Euler angles, angular
  velocity: 12 numbers) followed by the range estimates r̂_ij of its edge slots (0 where the
  graph at t has no such edge, or where the edge has no estimate);
- action: the input ``action`` names, in [−action_scale, action_scale] per number, held over
  the control period;
- reward: minus the norm of the vehicle's formation error at the end of the step (0 for a
  vehicle that has none: no neighbour at t).

An episode ends (``truncations``) at the spec's duration, and (``terminations``) when the run
leaves its bounds or a number becomes NaN; ``infos`` then carry the reason. ``observation`` and
``reward`` take callables ``f(sim, agent)`` instead, ``sim`` the ``cohort.Simulation``.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
from gymnasium import spaces
from pettingzoo import ParallelEnv as _PettingZooParallelEnv  # type: ignore[import-untyped]

import cohort

_BODY = ("body.position", "body.velocity", "body.euler", "body.angular_velocity")


def own_state_and_ranges(sim: cohort.Simulation, agent: str) -> np.ndarray:
    """The default observation: the body state, then the range estimates of its edge slots."""
    seen = sim.observe(agent)
    body = [seen[k] for k in _BODY]
    edges = sim.observe_edges()
    mine = [k for k, (receiver, _) in enumerate(sim.edges) if receiver == agent]
    if "range_estimate" in edges:
        ranges = np.where(edges["active"][mine], edges["range_estimate"][mine, 0], 0.0)
    else:
        ranges = np.zeros(len(mine))
    return np.nan_to_num(np.concatenate([*body, ranges]), nan=0.0)


def minus_formation_error(sim: cohort.Simulation, agent: str) -> float:
    """The default reward: −‖e_i‖, the vehicle's formation error (0 without one)."""
    e = sim.formation_errors()[sim.agents.index(agent)]
    return 0.0 if np.isnan(e).any() else -float(np.linalg.norm(e))


class ParallelEnv(_PettingZooParallelEnv):
    """A spec as a PettingZoo parallel environment (see the module)."""

    metadata = {"name": "cohort_parallel_v0", "render_modes": []}

    def __init__(
        self,
        spec: cohort.Spec | str,
        control_period: float,
        observation: Callable[[cohort.Simulation, str], np.ndarray] = own_state_and_ranges,
        action: str = "command_offset",
        reward: Callable[[cohort.Simulation, str], float] = minus_formation_error,
        action_scale: float = 1.0,
    ) -> None:
        if not control_period > 0.0:
            raise ValueError(f"control_period must be a positive number of seconds, got {control_period}")
        self.sim = cohort.Simulation(spec)
        self.control_period = float(control_period)
        self._observation = observation
        self._reward = reward
        self.action_input = action
        self.action_scale = float(action_scale)
        self.possible_agents = list(self.sim.agents)
        self.agents = list(self.possible_agents)
        self._action_dims: dict[str, int] = {}
        for a in self.possible_agents:
            dims = dict(self.sim.inputs(a))
            if action not in dims:
                raise ValueError(
                    f"agent `{a}` has no external input `{action}` for the actions to set (its inputs: "
                    f"{sorted(dims) or 'none'}): give it an `External` sensor of `{action}` and wrap its "
                    f'protocol in `{{"CommandOffset": (protocol: ...)}}`, or name another input with `action=`'
                )
            self._action_dims[a] = dims[action]
        self._initial = self.sim.snapshot()
        s = self.action_scale
        self._observation_spaces = {
            a: spaces.Box(-np.inf, np.inf, shape=(len(np.asarray(observation(self.sim, a))),), dtype=np.float64)
            for a in self.possible_agents
        }
        self._action_spaces = {
            a: spaces.Box(-s, s, shape=(self._action_dims[a],), dtype=np.float64) for a in self.possible_agents
        }

    def observation_space(self, agent: str) -> spaces.Box:
        return self._observation_spaces[agent]

    def action_space(self, agent: str) -> spaces.Box:
        return self._action_spaces[agent]

    def _observations(self) -> dict[str, np.ndarray]:
        return {a: np.asarray(self._observation(self.sim, a), dtype=np.float64) for a in self.agents}

    def reset(self, seed: int | None = None, options: dict[str, Any] | None = None):
        """Starts an episode at t = 0 (with `seed` for the run's noise and draws)."""
        if seed is None:
            self.sim.restore(self._initial)
        else:
            self.sim.reset(seed)
        for a in self.possible_agents:
            self.action_space(a).seed(seed)
        self.agents = list(self.possible_agents)
        return self._observations(), {a: {"t": self.sim.t} for a in self.agents}

    def step(self, actions: dict[str, np.ndarray]):
        """Holds each agent's action over the control period, advances, and observes."""
        for a in self.agents:
            value = np.clip(np.asarray(actions.get(a, np.zeros(self._action_dims[a])), dtype=np.float64),
                            -self.action_scale, self.action_scale)
            self.sim.set_input(a, self.action_input, value)
        until = min(self.sim.t + self.control_period, self.sim.duration)
        status = self.sim.advance(until)
        observations = self._observations()
        rewards = {a: float(self._reward(self.sim, a)) for a in self.agents}
        diverged = status != "ok"
        ended = self.sim.t >= self.sim.duration - 1e-9
        terminations = {a: diverged for a in self.agents}
        truncations = {a: ended and not diverged for a in self.agents}
        info = {"t": self.sim.t} | ({"error": self.sim.error} if diverged else {})
        infos = {a: dict(info) for a in self.agents}
        if diverged or ended:
            self.agents = []
        return observations, rewards, terminations, truncations, infos
