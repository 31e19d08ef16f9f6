"""The closed loop as a Gymnasium-style environment (the Gymnasium API without the package).

An episode follows a scenario's timeline in simulation. The robot's perception (audition,
vision) and the paper's selective attention run inside the environment as the robot's
cognition; the agent chooses the gaze. ``info["paper_action"]`` is the gaze that the paper's
attention asked for during the last step, which :class:`PaperPolicy` applies.
"""
from __future__ import annotations

import math
from typing import Any, Callable, Optional

import numpy as np

from . import _avsa

RewardFn = Callable[[dict, dict], float]


def default_reward(obs: dict, info: dict) -> float:
    """+1 for a step that ends with the robot looking at the object that sounded most recently.

    "Looking at" is ground truth, not the robot's belief: among the scenario's objects whose
    centre projects into the left image, the one nearest the optical axis
    (``info["gaze_object"]``); "sounded most recently" is the object whose sound started last
    (``info["last_sounded"]``). 0 otherwise, and 0 before any sound.
    """
    del obs
    return 1.0 if info["last_sounded"] is not None and info["gaze_object"] == info["last_sounded"] else 0.0


class Env:
    """``Env(scenario, seed=None, step_s=None, max_steps=0, reward=default_reward, **run_options)``.

    ``scenario``: an :class:`avsa.Scenario` or a path. ``step_s``: simulated seconds per step
    (default: the scenario's camera frame period). ``max_steps``: truncate after this many steps
    (0: only the timeline's end or the hour guard stops an episode). ``reward``: a callable
    ``reward(obs, info) -> float``. ``run_options``: ``size=(w, h)``, ``frame_rate``,
    ``every_frame``, ``audio``, ``vision``, ``cancellation``, ``until_key``, as :func:`avsa.run`.

    Observations (a dict): ``left``, ``right`` (h, w, 3) uint8, the latest stereo frame;
    ``audio`` (n, 4) float32, every sample of the step (ext left, ext right, int left, int
    right); ``joint_positions``, ``joint_velocities`` (8,) float64 in :data:`avsa.JOINT_NAMES`
    order; ``zoom`` (2,) float64; ``events``: the audition's, vision's, attention's and the
    timeline's key events of the step, as dicts like the lines of events.jsonl.

    Actions: a (7,) float array, the gaze command's fields in :data:`avsa.ACTION_NAMES` order
    (body yaw, neck pan, tilt, roll, camera pan, tilt in radians, zoom factor); NaN keeps a
    field's current target. Values outside ``action_space``'s bounds raise ``ValueError``.

    An environment is used from the thread that called :meth:`reset` (its renderer's GL context
    belongs to that thread); two environments in two threads run in parallel.
    """

    metadata = {"render_modes": ["rgb_array"]}

    def __init__(self, scenario: Any, seed: Optional[int] = None, step_s: Optional[float] = None,
                 max_steps: int = 0, reward: RewardFn = default_reward, **run_options: Any):
        from . import Scenario  # the package's wrapper

        sc = scenario if isinstance(scenario, Scenario) else Scenario.load(scenario)
        unknown = set(run_options) - {"size", "frame_rate", "every_frame", "audio", "vision",
                                      "cancellation", "until_key"}
        if unknown:
            raise ValueError(f"Env: unknown option(s) {sorted(unknown)}")
        if not callable(reward):
            raise ValueError("reward: expected a callable reward(obs, info) -> float")
        options = dict(run_options)
        options["seed"] = seed
        self.scenario = sc
        self.reward_fn = reward
        self.render_mode = "rgb_array"
        self._env = _avsa._Environment(sc._native, options, 0.0 if step_s is None else float(step_s),
                                       int(max_steps))
        w, h = self._env.image_size
        bounds = self._env.action_bounds()
        self.action_space = {
            "shape": (7,), "dtype": "float64", "names": list(_avsa.ACTION_NAMES),
            "low": np.array([b[0] for b in bounds]), "high": np.array([b[1] for b in bounds]),
            "nan_keeps": True,
        }
        self.observation_space = {
            "left": {"shape": (h, w, 3), "dtype": "uint8", "low": 0, "high": 255},
            "right": {"shape": (h, w, 3), "dtype": "uint8", "low": 0, "high": 255},
            "audio": {"shape": (None, 4), "dtype": "float32", "low": -1.0, "high": 1.0},
            "joint_positions": {"shape": (8,), "dtype": "float64", "names": list(_avsa.JOINT_NAMES)},
            "joint_velocities": {"shape": (8,), "dtype": "float64", "names": list(_avsa.JOINT_NAMES)},
            "zoom": {"shape": (2,), "dtype": "float64", "low": 1.0,
                     "high": float(self.action_space["high"][6])},
            "events": {"type": "list of dict"},
        }
        self._last: Optional[dict] = None

    @property
    def step_s(self) -> float:
        """Simulated seconds per step."""
        return self._env.step_s

    @property
    def focus_sequence(self) -> list:
        """The attention's focus at every key of the timeline reached so far."""
        return self._env.focus_sequence

    def _split(self, raw: dict) -> tuple[dict, dict]:
        obs = {
            "left": raw["left"], "right": raw["right"], "audio": raw["audio"],
            "joint_positions": raw["joint_positions"], "joint_velocities": raw["joint_velocities"],
            "zoom": np.array(raw["zoom"]), "events": raw["events"],
        }
        info = {k: raw[k] for k in ("t", "frame_t", "new_frame", "audio_first_sample", "focus",
                                    "keys", "paper_action", "truth", "last_sounded",
                                    "gaze_object", "moving")}
        info["focus_sequence"] = self._env.focus_sequence
        return obs, info

    def reset(self, seed: Optional[int] = None, options: Optional[dict] = None) -> tuple[dict, dict]:
        """A new episode (the scenario's seed, or ``seed``); returns ``(obs, info)``.

        ``options`` is accepted for the Gymnasium API; it must be empty or None.
        """
        if options:
            raise ValueError(f"reset(options=...): no options are supported, got {sorted(options)}")
        raw = self._env.reset(seed)
        self._last = raw
        return self._split(raw)

    def step(self, action: Any) -> tuple[dict, float, bool, bool, dict]:
        """Applies ``action``, runs the loop for ``step_s``; returns
        ``(obs, reward, terminated, truncated, info)``."""
        if action is None:
            action = np.full(7, math.nan)
        arr = np.asarray(action)
        if arr.dtype == object:
            raise ValueError("action: expected a float array of shape (7,), got objects")
        raw = self._env.step(arr)
        self._last = raw
        obs, info = self._split(raw)
        reward = float(self.reward_fn(obs, info))
        return obs, reward, bool(raw["terminated"]), bool(raw["truncated"]), info

    def render(self) -> Optional[np.ndarray]:
        """The latest left image (``rgb_array``)."""
        return None if self._last is None else self._last["left"]

    def close(self) -> None:
        """Nothing to release beyond what garbage collection frees."""
        self._last = None


class PaperPolicy:
    """The paper's selective attention and gaze (Fig. 10): the gaze its attention asked for in
    the last step. With it, an episode reaches the focus sequence of ``avsa run``."""

    def __call__(self, obs: dict, info: dict) -> np.ndarray:
        del obs
        return info["paper_action"]

    act = __call__


class RandomPolicy:
    """Uniform random gaze within the action bounds, seeded (a baseline to compare against)."""

    def __init__(self, env: Env, seed: int = 0):
        self._rng = np.random.default_rng(seed)
        self._low = env.action_space["low"]
        self._high = env.action_space["high"]

    def __call__(self, obs: dict, info: dict) -> np.ndarray:
        del obs, info
        return self._rng.uniform(self._low, self._high)

    act = __call__
