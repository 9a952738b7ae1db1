"""friq: fuzzy rule-bases learned by FRIQ-learning on top of FIVE interpolation."""

from collections.abc import Callable, Iterable, Mapping, Sequence
from os import PathLike
from typing import Any, Protocol, TypedDict

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "FriqError",
    "FriqFileNotFoundError",
    "FriqValueError",
    "Interrupted",
    "NotReducedWarning",
    "NotSolvedWarning",
    "Rule",
    "RuleBase",
    "evaluate",
    "load",
    "parse",
    "reduce",
    "report",
    "sweep",
    "train",
]

_Path = str | PathLike[str]
_Setting = float | int | str
_Floats = NDArray[np.float64]

class FriqError(Exception):
    """An error friq reports; `str(e)` is the located message (`file:line:col`, caret, hint)."""

    result: RuleBase | None
    """What `train` learned before the error, when learning had begun."""

class FriqValueError(FriqError, ValueError):
    """A bad value: a file that does not parse, a setting out of range, a state's shape or NaN."""

class FriqFileNotFoundError(FriqError, FileNotFoundError):
    """A file or folder friq needs is missing."""

class Interrupted(KeyboardInterrupt):
    """Ctrl-C stopped `train` or `reduce` after the current episode or trial."""

    result: RuleBase
    """What was learned or accepted so far."""

class NotSolvedWarning(UserWarning):
    """`train` finished without solving the task (the command line's exit code 1)."""

class NotReducedWarning(UserWarning):
    """`reduce` kept its input unchanged, or its result does not hold on the held-out starts."""

class Environment(Protocol):
    """Any object with Gymnasium's `Env` interface.

    `reset(seed=...)` returns `(observation, info)`; `step(action)` returns
    `(observation, reward, terminated, truncated, info)`. An optional `action_space`
    (`Discrete` or `Box`) decides how action values are passed.
    """

    def reset(self, *, seed: int | None = None) -> tuple[Any, Any]: ...
    def step(self, action: Any) -> tuple[Any, Any, Any, Any, Any]: ...

_Env = str | Environment | Callable[[], Environment] | type

class Rule:
    """One rule of a rule-base."""

    @property
    def states(self) -> list[float | None]:
        """One value per state dimension; `None` is `any`."""
    @property
    def action(self) -> float:
        """The action value."""
    @property
    def q(self) -> float:
        """The rule's q."""

class RuleBase:
    """A rule-base (a `.frb` file) loaded into FIVE; immutable."""

    @property
    def name(self) -> str: ...
    @property
    def environment(self) -> str | None:
        """The environment the file names, if any."""
    @property
    def state_names(self) -> list[str]: ...
    @property
    def action_name(self) -> str: ...
    @property
    def action_names(self) -> list[str]: ...
    @property
    def actions(self) -> list[float]:
        """The action terms' values, in order."""
    @property
    def path(self) -> str | None:
        """The file it was read from or written to."""
    @property
    def rules(self) -> list[Rule]: ...
    @property
    def solved(self) -> bool | None:
        """For a result of `train`: the stop test held and the greedy run succeeded."""
    @property
    def stop_test_held(self) -> bool | None:
        """For a result of `train`: the stop test held after the last episode."""
    @property
    def episodes(self) -> int | None:
        """For a result of `train`: the training episodes it ran."""
    def q(self, state: ArrayLike, action: ArrayLike) -> Any:
        """q at state-action points: a float, or an array of shape (n,)."""
    def q_values(self, state: ArrayLike) -> _Floats:
        """q of every action term at a state (shape (a,)) or at n states (shape (n, a))."""
    def best_action(self, state: ArrayLike) -> tuple[Any, Any]:
        """`(action value, q)` of the first maximum: floats, or two arrays of shape (n,)."""
    def policy(self, observation: ArrayLike) -> Any:
        """The action value for an observation (a float) or n of them (an array of shape
        (n,)), quantised as learning did."""
    def to_frb(self) -> str:
        """The rule file's text in canonical form."""
    def save(self, path: _Path) -> None:
        """Write the rule file atomically."""
    def __len__(self) -> int: ...

class Stats(TypedDict):
    mean: float
    min: float
    max: float

class Evaluation(TypedDict):
    episodes: int
    successes: int
    success_rate: float
    interval: tuple[float, float]
    """Wilson 95% interval of the success rate."""
    steps: Stats
    rewards: Stats

def load(path: _Path) -> RuleBase:
    """Read a rule file; a bad file raises `FriqValueError` with `file:line:col`."""

def parse(text: str, name: str = "<string>") -> RuleBase:
    """Parse a rule file's text; `name` is shown in error messages."""

def report(
    rb: RuleBase,
    dir: _Path,
    env: _Env | None = None,
    *,
    format: str = "md",
    usage: bool = True,
    templates: _Path | None = None,
) -> str:
    """Write the report folder of `friq report`; returns the report's path."""

def train(
    rb: RuleBase,
    env: _Env | None = None,
    *,
    seed: int = 0,
    max_episodes: int | None = None,
    settings: Mapping[str, _Setting] | None = None,
    out: _Path | None = None,
) -> RuleBase:
    """FRIQ-learning from `rb` (`friq train`); `out` also writes the rule file and its log."""

def reduce(
    rb: RuleBase,
    env: _Env | None = None,
    *,
    strategy: str | None = None,
    settings: Mapping[str, _Setting] | None = None,
    out: _Path | None = None,
    executor: Any = None,
) -> RuleBase:
    """Rule-base reduction (`friq reduce`); `out` also writes the rule file and its log;
    `executor` spreads the candidates' episodes over its workers."""

def evaluate(
    rb: RuleBase,
    env: _Env | None = None,
    *,
    episodes: int = 100,
    seed: int = 1,
    executor: Any = None,
) -> Evaluation:
    """Greedy episodes without learning (`friq evaluate`); `executor` splits the starts over
    its workers."""

class SweepRun(TypedDict):
    """A run of `sweep`: the keys and figures of a run in `friq sweep`'s summary.json."""

    name: str
    seed: int
    settings: dict[str, _Setting]
    episodes: int
    stop_test_held: bool
    rules_learned: int
    rules_reduced: int | None
    judged_episodes: int
    successes: int
    success_rate: float
    success_interval: tuple[float, float]
    mean_reward: float
    reward_threshold: float | None
    meets_threshold: bool
    cpu_seconds: float

def sweep(
    seed: RuleBase,
    env: str | type | Callable[[], Environment] | None = None,
    seeds: Iterable[int] | None = None,
    settings: Mapping[str, _Setting | Sequence[_Setting]] | None = None,
    extract: bool = True,
    executor: Any = None,
    *,
    judge_seed: int = 1_000_000,
    strategy: str | None = None,
) -> list[SweepRun]:
    """Train (and reduce) `seed` once per training seed and setting values, in process or on
    an executor's workers (`friq.ray.Executor` for Ray)."""
