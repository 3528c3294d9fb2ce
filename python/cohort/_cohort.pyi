"""Type stubs of the extension module (checked by ``python -m mypy.stubtest cohort``)."""

import os
import pathlib
from collections.abc import Callable, Iterable
from typing import Any, Literal, Protocol, final

import numpy
import numpy.typing

__all__ = [
    "PathError",
    "Run",
    "RunError",
    "Simulation",
    "Snapshot",
    "Spec",
    "SpecError",
    "Table",
    "__version__",
    "define_law",
    "list_plugins",
    "load",
    "merge_shards",
    "run",
    "sweep",
]

__version__: str

_Path = str | os.PathLike[str]
_Progress = bool | Callable[[float], object] | None
_Value = bool | int | float | str | tuple[Any, ...] | list[Any]

class _ArrowStream(Protocol):
    """Anything with the Arrow PyCapsule stream interface (a pyarrow or polars table)."""

    def __arrow_c_stream__(self, requested_schema: object | None = None) -> object: ...

class SpecError(ValueError):
    """A spec, a path into it or a sweep is wrong."""

    message: str
    file: str | None
    line: int | None
    column: int | None

class PathError(SpecError):
    """A path of ``Spec.set`` names no value of the spec."""

    path: str

class RunError(RuntimeError):
    """A run could not start, or failed (its ``Run`` is then in ``run``)."""

    run: Run

@final
class Spec:
    @property
    def text(self) -> str: ...
    @property
    def file(self) -> pathlib.Path: ...
    @property
    def name(self) -> str: ...
    def set(self, path: str, value: _Value, *, raw: bool = False) -> None: ...
    def check(self, *, no_limits: bool = False) -> dict[str, Any]: ...
    def sensitivity(
        self,
        wrt: list[str],
        of: Literal["formation_integrated_error", "formation_final_error"] = "formation_integrated_error",
        *,
        check: bool = False,
        step: float = 0.0001,
    ) -> dict[str, Any]: ...
    def copy(self) -> Spec: ...
    def __copy__(self) -> Spec: ...
    def __deepcopy__(self, memo: Any, /) -> Spec: ...

@final
class Table:
    @property
    def columns(self) -> list[str]: ...
    @property
    def num_rows(self) -> int: ...
    def __len__(self) -> int: ...
    def __arrow_c_schema__(self) -> object: ...
    def __arrow_c_stream__(self, requested_schema: object | None = None) -> object: ...
    def column(self, name: str) -> numpy.typing.NDArray[Any]: ...
    def to_arrow(self) -> Any: ...
    def to_pandas(self) -> Any: ...
    def to_polars(self) -> Any: ...

@final
class Run:
    @property
    def status(self) -> Literal["ok", "diverged", "interrupted", "failed"]: ...
    @property
    def error(self) -> str | None: ...
    @property
    def summary(self) -> dict[str, Any]: ...
    @property
    def out(self) -> pathlib.Path | None: ...
    @property
    def agents(self) -> Table: ...
    @property
    def edges(self) -> Table: ...

def load(path: _Path | None = None, *, text: str | None = None, name: str | None = None) -> Spec: ...
def run(
    spec: Spec | _Path,
    out: _Path | None = None,
    format: Literal["csv", "parquet"] | None = None,
    threads: int | None = None,
    progress: _Progress = None,
    *,
    force: bool = False,
    no_limits: bool = False,
) -> Run: ...
def sweep(
    sweep: _Path,
    threads: int | None = None,
    out: _Path | None = None,
    format: Literal["csv", "parquet"] | None = None,
    progress: _Progress = None,
    shard: tuple[int, int] | str | None = None,
    lanes: Literal[1, 4] | None = None,
) -> Table: ...
def merge_shards(tables: Iterable[Table | _ArrowStream]) -> Table: ...
def list_plugins() -> list[dict[str, Any]]: ...

@final
class Snapshot:
    @property
    def t(self) -> float: ...

@final
class Simulation:
    def __new__(cls, spec: Spec | _Path, threads: int | None = None) -> Simulation: ...
    @property
    def t(self) -> float: ...
    @property
    def duration(self) -> float: ...
    @property
    def step(self) -> float: ...
    @property
    def agents(self) -> list[str]: ...
    @property
    def edges(self) -> list[tuple[str, str]]: ...
    @property
    def error(self) -> str | None: ...
    def inputs(self, agent: str) -> list[tuple[str, int]]: ...
    def reset(self, seed: int | None = None) -> None: ...
    def advance(self, until: float) -> Literal["ok", "diverged"]: ...
    def observe(self, agent: str | None = None) -> dict[str, numpy.typing.NDArray[numpy.float64]]: ...
    def observe_edges(self) -> dict[str, numpy.typing.NDArray[Any]]: ...
    def formation_errors(self) -> numpy.typing.NDArray[numpy.float64]: ...
    def set_input(self, agent: str, signal: str, value: list[float] | numpy.typing.NDArray[numpy.float64]) -> None: ...
    def state(self) -> numpy.typing.NDArray[numpy.float64]: ...
    def snapshot(self) -> Snapshot: ...
    def restore(self, snapshot: Snapshot) -> None: ...

def define_law(
    name: str,
    function: Callable[..., Any],
    reads: list[str],
    writes: list[str] | dict[str, int],
    period: float,
) -> None: ...
