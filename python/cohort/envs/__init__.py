"""Environments for learning on cohort runs (``pip install cohort-sim[envs]`` installs what
they need): ``ParallelEnv``, a PettingZoo parallel environment of a spec."""

from cohort.envs.parallel_env import ParallelEnv

__all__ = ["ParallelEnv"]
