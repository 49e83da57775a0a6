"""rlscript from Python: every ``.rlgrid`` file is a Gymnasium environment.

- :func:`make` gives a :class:`gymnasium.Env` that follows the file's exact dynamics;
  :func:`register` makes it available to :func:`gymnasium.make`.
- :func:`load` gives a :class:`Scenario`, whose :meth:`Scenario.solve` returns the exact
  optimum and :meth:`Scenario.run` trains the file's learners, as ``rlscript run`` does.
- :func:`check` returns a file's diagnostics; :func:`evaluate` scores a policy exactly.

A file or text that has errors raises :class:`ScenarioError`, whose message is the
diagnostic as the command line prints it. Everything is computed by the Rust core: this
package only converts its answers into Python and numpy values.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from typing import Any, Dict, List, Optional, Sequence, Union

import numpy as np

from . import _rlscript
from ._rlscript import ScenarioError

__all__ = [
    "ScenarioError",
    "Scenario",
    "Solution",
    "load",
    "make",
    "register",
    "check",
    "evaluate",
]

PathOrText = Union[str, "os.PathLike[str]"]


def _is_text(path_or_text: PathOrText) -> bool:
    """A string with a line break is a scenario's text; anything else names a file."""
    return isinstance(path_or_text, str) and "\n" in path_or_text


@dataclass(frozen=True)
class Solution:
    """The exact optimum by value iteration.

    ``values[s]`` is V(s), ``q[s, a]`` is Q(s, a) (``-inf`` where ``a`` is not allowed),
    ``policy[s]`` the greedy action (``-1`` where there is none: walls, goals, holes).
    """

    values: np.ndarray
    q: np.ndarray
    policy: np.ndarray
    iterations: int
    converged: bool


class Scenario:
    """A checked scenario and its compiled model. Made by :func:`load`."""

    def __init__(self, model: "_rlscript.Model") -> None:
        self._model = model

    def __repr__(self) -> str:
        return f"<rlscript.Scenario {self.name!r} from {self._model.file!r}>"

    @property
    def name(self) -> str:
        """The scenario's name (its `scenario` line, or the file's stem)."""
        return self._model.name

    @property
    def rows(self) -> int:
        return self._model.rows

    @property
    def cols(self) -> int:
        return self._model.cols

    @property
    def n_states(self) -> int:
        """``rows * cols``: state ``row * cols + col``, row 0 at the top."""
        return self._model.n_states

    @property
    def n_actions(self) -> int:
        return self._model.n_actions

    @property
    def actions(self) -> List[str]:
        """The action names in the file's order: action ``a`` is ``actions[a]``."""
        return list(self._model.actions)

    @property
    def discount(self) -> float:
        return self._model.discount

    @property
    def episode_limit(self) -> Optional[int]:
        """Steps after which an episode is truncated, or ``None``."""
        return self._model.episode_limit

    @property
    def warnings(self) -> str:
        """The file's warnings as the command line prints them ("" when none)."""
        return self._model.warnings

    def export(self) -> Dict[str, Any]:
        """The model as ``rlscript export`` writes it, read by :func:`json.loads`."""
        return json.loads(self._model.export_json())

    def solve(
        self, discount: Optional[float] = None, iterations: Optional[int] = None
    ) -> Solution:
        """Value iteration, as ``rlscript solve``: to convergence, or exactly
        ``iterations`` sweeps from V = 0 (CS188's V_k); ``discount`` defaults to the file's.
        The GIL is released while it runs."""
        v, q, policy, sweeps, converged = self._model.solve(discount, iterations)
        return Solution(
            values=np.asarray(v, dtype=np.float64),
            q=np.asarray(q, dtype=np.float64).reshape(self.n_states, self.n_actions),
            policy=np.asarray(policy, dtype=np.int64),
            iterations=sweeps,
            converged=converged,
        )

    def run(
        self,
        seed: Optional[int] = None,
        episodes: Optional[int] = None,
        runs: Optional[int] = None,
        learner: Union[None, str, Sequence[str]] = None,
    ) -> Dict[str, Any]:
        """Train the file's learners and check its expectations, as ``rlscript run``
        with ``--seed``, ``--episodes``, ``--runs`` and ``--learner``.

        Returns the report of ``rlscript run --format json`` (``docs/json.md``) as a dict,
        with every table and curve of numbers as a numpy array (``nan`` where the JSON
        has ``null``). The GIL is released while it trains."""
        learners = [learner] if isinstance(learner, str) else learner
        text = self._model.run_json(
            seed, episodes, runs, None if learners is None else list(learners)
        )
        return _with_arrays(json.loads(text))

    def evaluate(self, policy: Any) -> Dict[str, Any]:
        """The exact success probability, expected return and length of ``policy``.

        ``policy`` is one action index per state (an array of ``n_states`` integers,
        negative for none), or a Q table of shape ``(n_states, n_actions)``, read as its
        greedy policy ``q.argmax(axis=1)``. The figures are those of an episode as the
        file runs it (within its episode limit when it has one), next to the optimum's:
        ``success_probability``, ``expected_return``, ``expected_length``,
        ``optimal_success_probability``, ``optimal_return``, ``gap_to_optimum``
        (``None`` where undefined) and ``converged``."""
        actions = np.asarray(policy)
        if actions.ndim == 2:
            actions = actions.argmax(axis=1)
        if actions.ndim != 1 or not np.issubdtype(actions.dtype, np.integer):
            raise ValueError(
                "a policy is one integer action per state, or a Q table of shape "
                f"({self.n_states}, {self.n_actions})"
            )
        return self._model.evaluate(actions.astype(np.int64).tolist())


def _with_arrays(value: Any) -> Any:
    """Every list of numbers, and list of equal rows of numbers, becomes a numpy array."""
    if isinstance(value, dict):
        return {k: _with_arrays(v) for k, v in value.items()}
    if isinstance(value, list):
        array = _numbers(value)
        return [_with_arrays(v) for v in value] if array is None else array
    return value


def _numbers(value: List[Any]) -> Optional[np.ndarray]:
    """The list as an array (``null`` as ``nan``), or ``None`` when it is not numbers."""
    table = bool(value) and all(isinstance(row, list) for row in value)
    rows = value if table else [value]
    flat = [x for row in rows for x in row]
    is_number = [isinstance(x, (int, float)) and not isinstance(x, bool) for x in flat]
    if (
        not any(is_number)
        or len({len(row) for row in rows}) != 1
        or not all(n or x is None for n, x in zip(is_number, flat))
    ):
        return None
    floats = any(x is None or isinstance(x, float) for x in flat)
    array = np.array(
        [[np.nan if x is None else x for x in row] for row in rows],
        dtype=np.float64 if floats else np.int64,
    )
    return array if table else array[0]


def load(path_or_text: PathOrText, **limits: int) -> Scenario:
    """Load a scenario from a file, or from its text (a string with a line break).

    ``limits`` raise the command line's limits by name: ``max_cells``, ``max_steps``,
    ``max_episodes``, ``max_sweeps``, ``max_input_bytes``, ``max_state_sweeps``,
    ``max_memory``. Raises :class:`ScenarioError` when it has errors."""
    if isinstance(path_or_text, Scenario):
        return path_or_text
    if _is_text(path_or_text):
        return Scenario(_rlscript.load_text(path_or_text, limits or None))
    return Scenario(_rlscript.load_path(os.fspath(path_or_text), limits or None))


def check(path_or_text: PathOrText) -> List[Dict[str, Any]]:
    """The diagnostics of a file or text, errors and warnings, as ``rlscript check
    --format json`` gives them: one dict each with ``code``, ``severity``, ``message``,
    ``labels`` (with lines and columns), ``help`` and ``file``. Empty when it is clean."""
    if _is_text(path_or_text):
        text = _rlscript.check_json(text=path_or_text)
    else:
        text = _rlscript.check_json(path=os.fspath(path_or_text))
    return json.loads(text)["files"][0]["diagnostics"]


def evaluate(path_or_text: Union[PathOrText, Scenario], policy: Any) -> Dict[str, Any]:
    """Score a policy exactly: :meth:`Scenario.evaluate` of the loaded file."""
    return load(path_or_text).evaluate(policy)


def make(path_or_text: Union[PathOrText, Scenario], **overrides: Any) -> "RlgridEnv":
    """A Gymnasium environment of the file: :class:`rlscript.env.RlgridEnv`.

    ``overrides``: ``render_mode`` (``"ansi"`` or ``"rgb_array"``), ``episode_limit``
    (steps, or ``None`` for none, instead of the file's) and the limits of :func:`load`."""
    return RlgridEnv(path_or_text, **overrides)


def register(path_or_text: PathOrText, id: str, **kwargs: Any) -> None:
    """Register the file with Gymnasium as ``id``, so that ``gymnasium.make(id, ...)``
    builds it (with ``max_episode_steps`` and the standard wrappers). ``kwargs`` are
    passed to :func:`make` each time."""
    import gymnasium

    scenario = path_or_text if _is_text(path_or_text) else os.fspath(path_or_text)
    gymnasium.register(
        id=id,
        entry_point="rlscript.env:RlgridEnv",
        kwargs={"scenario": scenario, **kwargs},
    )


from .env import RlgridEnv  # noqa: E402  (the environment needs `load` above)

__all__.append("RlgridEnv")
