"""The Gymnasium environment of an ``.rlgrid`` file.

Laid out like Gymnasium's toy-text environments (FrozenLake, CliffWalking): the
observation is the state ``row * cols + col``, the action an index into the file's
``actions`` line, and ``P[s][a]`` the list of ``(prob, next_state, reward, terminated)``
of ``rlscript export``. Each step draws one uniform from ``self.np_random`` and the Rust
core picks the outcome with it (a stochastic reward draws more), so ``reset(seed=s)``
reproduces an episode exactly, and seeding follows Gymnasium's conventions.
"""

from __future__ import annotations

from typing import Any, Dict, List, Optional, SupportsFloat, Tuple

import gymnasium
import numpy as np
from gymnasium import spaces

import rlscript

_FILE_LIMIT = object()


class RlgridEnv(gymnasium.Env):
    """A scenario as a :class:`gymnasium.Env`; made by :func:`rlscript.make`.

    - ``terminated`` on reaching a goal or hole (or an exit's end); a cliff sends the
      agent back to the start without ending the episode.
    - ``truncated`` once the episode has lasted the file's ``episode limit`` steps (or
      ``episode_limit`` given here); never when there is none.
    - ``info``: ``prob``, the probability of the transition taken (1 at reset), as
      FrozenLake gives it, and ``action_mask``, 1 for each action allowed in the new
      state. An action that is not allowed where the agent is (CS188's ``exit`` off an
      exit cell) leaves it in place with reward 0.
    """

    metadata = {"render_modes": ["ansi", "rgb_array"], "render_fps": 4}

    def __init__(
        self,
        scenario: Any,
        render_mode: Optional[str] = None,
        episode_limit: Any = _FILE_LIMIT,
        **limits: int,
    ) -> None:
        self.scenario = rlscript.load(scenario, **limits)
        model = self.scenario._model
        self._model = model
        self.observation_space = spaces.Discrete(model.n_states)
        self.action_space = spaces.Discrete(model.n_actions)
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(
                f"render_mode {render_mode!r} is not one of {self.metadata['render_modes']}"
            )
        self.render_mode = render_mode
        self.episode_limit: Optional[int] = (
            model.episode_limit if episode_limit is _FILE_LIMIT else episode_limit
        )
        self.initial_state_distrib = np.asarray(model.start_distribution())
        self._masks = np.array(
            [[(m >> a) & 1 for a in range(model.n_actions)] for m in model.allowed()],
            dtype=np.int8,
        ).reshape(model.n_states, model.n_actions)
        self._P: Optional[Dict[int, Dict[int, List[Tuple[float, int, float, bool]]]]] = None
        self.s = model.start(0.0)
        self.lastaction: Optional[int] = None
        self._elapsed = 0

    @property
    def P(self) -> Dict[int, Dict[int, List[Tuple[float, int, float, bool]]]]:
        """``P[s][a]``: ``(prob, next_state, reward, terminated)`` for every outcome, as
        ``rlscript export`` gives it (built on first use)."""
        if self._P is None:
            table = self.scenario.export()["P"]
            self._P = {
                s: {
                    a: [(float(p), int(n), float(r), bool(t)) for p, n, r, t in outcomes]
                    for a, outcomes in enumerate(row)
                }
                for s, row in enumerate(table)
            }
        return self._P

    def _info(self, prob: float) -> Dict[str, Any]:
        return {"prob": prob, "action_mask": self._masks[self.s].copy()}

    def reset(
        self, *, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None
    ) -> Tuple[int, Dict[str, Any]]:
        super().reset(seed=seed)
        self.s = self._model.start(float(self.np_random.random()))
        self.lastaction = None
        self._elapsed = 0
        return int(self.s), self._info(1.0)

    def step(self, action: Any) -> Tuple[int, SupportsFloat, bool, bool, Dict[str, Any]]:
        a = int(action)
        if not 0 <= a < self.action_space.n:
            raise ValueError(f"action {a} is not in {self.action_space}")
        uniform = float(self.np_random.random())
        next_state, reward, prob, terminated, _success = self._model.step(
            self.s, a, uniform, self.np_random.random
        )
        self.s = next_state
        self.lastaction = a
        self._elapsed += 1
        truncated = self.episode_limit is not None and self._elapsed >= self.episode_limit
        return int(next_state), float(reward), bool(terminated), bool(truncated), self._info(prob)

    def render(self) -> Any:
        if self.render_mode is None:
            gymnasium.logger.warn(
                "You are calling render method without specifying any render mode. "
                'Pass render_mode="ansi" or "rgb_array" to rlscript.make.'
            )
            return None
        if self.render_mode == "ansi":
            return self._model.ansi(self.s, self.lastaction)
        height, width, pixels = self._model.rgb(self.s)
        return np.frombuffer(pixels, dtype=np.uint8).reshape(height, width, 3).copy()
