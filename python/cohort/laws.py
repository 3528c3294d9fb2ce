"""Laws written in Python: ``@cohort.protocol`` makes a function an agent's formation law.

A spec puts the law in an agent's ``protocol`` slot by name::

    protocol: {"PythonLaw": (law: "consensus")}

and the run calls the function every ``period`` seconds, once for all the agents whose
protocol it is, holding what it returns until the next call (a zero-order hold, as a sampled
sensor holds its samples)::

    @cohort.protocol(name="consensus", reads=["chain_state"], writes=["chain_input"], period=0.1)
    def consensus(t, signals):
        x, a = signals["chain_state"], signals["adjacency"]
        return -2.0 * (a.sum(axis=1)[:, None] * x - a @ x)

``signals`` holds each signal of ``reads`` as an array of shape (n, dim), one row per agent of
the spec in its order (a row of NaN for an agent that does not write it), and ``adjacency``, the
(n, n) weights a_ij of the graph active at t (row i receives from column j). The function
returns a dict of the signals of ``writes`` (or, for one write, the array), each of shape
(n, dim): the rows of the agents whose protocol is the law (``consensus.agents`` once a run of
the spec has started) are held, the others are not read. A signal of ``writes`` takes the
length of the part that reads it (the plant's
input, the inner loop's command); give ``writes={"name": n}`` for one no part reads. The law's
agents mix with agents of Rust laws in one spec. An exception raised in the function stops the
run, the recorders finish, and it reaches the caller of ``cohort.run`` or
``Simulation.advance`` with its traceback.

A call costs about 140 µs for three agents, against 0.6 µs for the same law in Rust
(``python/benches/law_cost.py``; the README's Python section): keep ``period`` no shorter than
the law needs. A period need not be a multiple of the time step: the run lands on its times.
"""

from collections.abc import Callable, Mapping, Sequence
from typing import Any, TypeVar

from cohort._cohort import define_law

F = TypeVar("F", bound=Callable[..., Any])


def protocol(
    name: str,
    reads: Sequence[str],
    writes: Sequence[str] | Mapping[str, int],
    period: float,
) -> Callable[[F], F]:
    """Defines the Python law ``name`` (replacing one of that name): see the module."""

    def define(function: F) -> F:
        w: list[str] | dict[str, int] = dict(writes) if isinstance(writes, Mapping) else list(writes)
        define_law(name, function, list(reads), w, float(period))
        return function

    return define
