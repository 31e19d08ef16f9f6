"""The closed loop as a Gymnasium environment (docs/python.md, "The loop as an environment").

An episode follows a scenario's timeline in simulation. The robot's perception (audition,
vision) and the paper's selective attention run inside the environment as the robot's
cognition; the agent chooses the gaze. ``info["paper_action"]`` is the gaze that the paper's
attention asked for during the last step, which :class:`PaperPolicy` applies.

Where the gymnasium package is importable, :class:`Env` is a ``gymnasium.Env`` with
``gymnasium.spaces``; otherwise it follows the same API with :mod:`avsa.spaces`.
"""
from __future__ import annotations

import math
import numbers
import os
from typing import Any, Callable, Optional

import numpy as np

from . import _avsa

try:  # the real thing where it is installed
    import gymnasium
    from gymnasium import spaces

    _EnvBase = gymnasium.Env
except ImportError:  # gymnasium is not a Debian package: the same API without it
    gymnasium = None
    from . import spaces

    class _EnvBase:
        """What gymnasium.Env gives every environment: ``np_random``, seeded at
        ``reset(seed=...)``; ``unwrapped``; ``spec``; ``metadata``; ``render_mode``."""

        metadata: dict = {"render_modes": []}
        render_mode: Optional[str] = None
        spec = None
        _np_random: Optional[np.random.Generator] = None
        _np_random_seed: Optional[int] = None

        @property
        def np_random(self) -> np.random.Generator:
            if self._np_random is None:
                self._np_random = np.random.default_rng()
                self._np_random_seed = None
            return self._np_random

        @np_random.setter
        def np_random(self, value: np.random.Generator) -> None:
            self._np_random = value

        @property
        def np_random_seed(self) -> Optional[int]:
            return self._np_random_seed

        @property
        def unwrapped(self) -> "_EnvBase":
            return self

        def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None):
            del options
            if seed is not None:
                self._np_random = np.random.default_rng(seed)
                self._np_random_seed = seed

        def __enter__(self):
            return self

        def __exit__(self, *args: Any) -> bool:
            self.close()
            return False


RewardFn = Callable[[dict, dict], float]
_MAX_SEED = 2**53
# A joint's position may pass its range by the stopper's give: the space allows this much.
_JOINT_MARGIN_RAD = 0.1


def default_reward(obs: dict, info: dict) -> float:
    """+1 for a step that ends with the robot looking at the object that sounded most recently.

    "Looking at" is ground truth, not the robot's belief: among the scenario's objects whose
    centre projects into the left image, the one nearest the optical axis
    (``info["gaze_object"]``); "sounded most recently" is the object whose sound started last
    (``info["last_sounded"]``). 0 otherwise, and 0 before any sound.
    """
    del obs
    return 1.0 if info["last_sounded"] is not None and info["gaze_object"] == info["last_sounded"] else 0.0


def _check(name: str, value: Any, kind: Any, expected: str) -> None:
    kinds = kind if isinstance(kind, tuple) else (kind,)
    if not isinstance(value, kinds) or isinstance(value, bool) and bool not in kinds:
        raise TypeError(f"{name}: expected {expected}, got {type(value).__name__}")


def _check_seed(name: str, seed: Any) -> Optional[int]:
    if seed is None:
        return None
    if isinstance(seed, bool) or not isinstance(seed, numbers.Integral):
        raise TypeError(f"{name}: expected an int from 0 to 2^53 or None, got {type(seed).__name__}")
    seed = int(seed)
    if not 0 <= seed <= _MAX_SEED:
        raise ValueError(f"{name}: expected an int from 0 to 2^53, got {seed}")
    return seed


def _run_options(options: dict) -> dict:
    """The environment's and avsa.run's keyword options, checked for their types."""
    known = {"size", "frame_rate", "every_frame", "audio", "vision", "cancellation", "until_key"}
    unknown = set(options) - known
    if unknown:
        raise ValueError(f"Env: unknown option(s) {sorted(unknown)} (expected some of {sorted(known)})")
    if options.get("size") is not None:
        size = options["size"]
        if (not isinstance(size, (tuple, list)) or len(size) != 2 or
                not all(isinstance(v, numbers.Integral) and not isinstance(v, bool) for v in size)):
            raise TypeError(f"size: expected (width, height) as two ints, got {size!r}")
        options["size"] = (int(size[0]), int(size[1]))
    if options.get("frame_rate") is not None:
        _check("frame_rate", options["frame_rate"], numbers.Real, "a number of Hz")
    for flag in ("every_frame", "audio", "vision", "cancellation"):
        if flag in options:
            _check(flag, options[flag], (bool, np.bool_), "True or False")
    if options.get("until_key") is not None:
        _check("until_key", options["until_key"], str, "a key's label")
    return options


class Env(_EnvBase):
    """``Env(scenario, seed=None, step_s=None, max_steps=0, reward=default_reward,
    render_mode=None, **run_options)``.

    ``scenario``: an :class:`avsa.Scenario` or a path. ``step_s``: simulated seconds per step
    (default: the scenario's camera frame period). ``max_steps``: truncate after this many steps
    (0: only the timeline's end or the hour guard stops an episode). ``reward``: a callable
    ``reward(obs, info) -> float``. ``render_mode``: None, ``"rgb_array"`` (``render()``
    returns the left and right images side by side) or ``"human"`` (the live view's window,
    ``avsa run --view``). ``run_options``: ``size=(w, h)``, ``frame_rate``, ``every_frame``,
    ``audio``, ``vision``, ``cancellation``, ``until_key``, as :func:`avsa.run`.

    ``observation_space`` is a ``Dict``: ``left``, ``right`` ``Box(0, 255, (h, w, 3), uint8)``,
    the latest stereo frame; ``audio`` ``Box(-1, 1, (N, 4), float32)``, the step's samples (ext
    left, ext right, int left, int right) in the first ``audio_samples`` rows, zeros after
    them (N: the most one step reads); ``audio_samples`` ``Box(0, N, (), int64)``;
    ``joint_positions`` (the joint ranges, 0.1 rad of give), ``joint_velocities`` (unbounded),
    ``(8,)`` float64 in :data:`avsa.JOINT_NAMES` order; ``zoom`` ``(2,)``. The step's events
    (audition, vision, attention, the timeline's keys, as dicts like the lines of events.jsonl)
    are ``info["events"]``.

    ``action_space`` is ``Box(low, high, (7,), float64)``: the gaze command's fields in
    :data:`avsa.ACTION_NAMES` order (body yaw, neck pan, tilt, roll, camera pan, tilt in
    radians, zoom factor). A NaN keeps a field's current target (outside the Box, accepted by
    ``step``); values outside the bounds raise ``ValueError``.

    Seeds: ``reset(seed=s)`` runs the episode with seed ``s`` (as ``avsa run --seed s``) and
    seeds ``np_random`` with it; ``reset()`` continues: the first unseeded episode uses the
    scenario's own seed, every later one a seed drawn from ``np_random``, so unseeded episodes
    differ and a sequence of them repeats for the same first seed.

    ``close()`` frees the simulator; any later ``reset``, ``step`` or ``render`` raises
    ``RuntimeError``. An environment is used from the thread that called :meth:`reset` (its
    renderer's GL context belongs to that thread); two environments in two threads run in
    parallel.
    """

    metadata = {"render_modes": ["rgb_array", "human"], "render_fps": 10}

    def __init__(self, scenario: Any, seed: Optional[int] = None, step_s: Optional[float] = None,
                 max_steps: int = 0, reward: RewardFn = default_reward,
                 render_mode: Optional[str] = None, **run_options: Any):
        from . import Scenario  # the package's wrapper

        if isinstance(scenario, Scenario):
            sc = scenario
        elif isinstance(scenario, (str, os.PathLike)):
            sc = Scenario.load(scenario)
        else:
            raise TypeError(f"scenario: expected an avsa.Scenario or a path, got {type(scenario).__name__}")
        seed = _check_seed("seed", seed)
        if step_s is not None:
            _check("step_s", step_s, numbers.Real, "a number of seconds or None")
        _check("max_steps", max_steps, numbers.Integral, "an int")
        if not callable(reward):
            raise TypeError("reward: expected a callable reward(obs, info) -> float")
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode: expected None, 'rgb_array' or 'human', got {render_mode!r}")
        options = _run_options(dict(run_options))
        options["seed"] = seed
        self.scenario = sc
        self.reward_fn = reward
        self.render_mode = render_mode
        self._env = _avsa._Environment(sc._native, options, 0.0 if step_s is None else float(step_s),
                                       int(max_steps), render_mode == "human")
        self._seed = sc.seed if seed is None else seed  # the first unseeded episode's
        self._episodes = 0
        self._view = None
        self.metadata = dict(self.metadata, render_fps=round(1.0 / self._env.step_s))
        w, h = self._env.image_size
        n = self._env.samples_per_step
        bounds = self._env.action_bounds()
        joints = self._env.joint_bounds()
        self.action_space = spaces.Box(np.array([b[0] for b in bounds]), np.array([b[1] for b in bounds]),
                                       (7,), np.float64)
        self.observation_space = spaces.Dict({
            "left": spaces.Box(0, 255, (h, w, 3), np.uint8),
            "right": spaces.Box(0, 255, (h, w, 3), np.uint8),
            "audio": spaces.Box(-1.0, 1.0, (n, 4), np.float32),
            "audio_samples": spaces.Box(0, n, (), np.int64),
            "joint_positions": spaces.Box(np.array([b[0] - _JOINT_MARGIN_RAD for b in joints]),
                                          np.array([b[1] + _JOINT_MARGIN_RAD for b in joints]),
                                          (8,), np.float64),
            "joint_velocities": spaces.Box(-np.inf, np.inf, (8,), np.float64),
            "zoom": spaces.Box(1.0, float(bounds[6][1]), (2,), np.float64),
        })
        self._last: Optional[dict] = None
        if render_mode == "human":  # no display: say so now, not at the first frame
            self._view = _avsa._View("avsa: " + sc.name)

    def _native(self):
        if self._env is None:
            raise RuntimeError("the environment is closed")
        return self._env

    @property
    def step_s(self) -> float:
        """Simulated seconds per step."""
        return self._native().step_s

    @property
    def focus_sequence(self) -> list:
        """The attention's focus at every key of the timeline reached so far."""
        return self._native().focus_sequence

    def _split(self, raw: dict) -> tuple[dict, dict]:
        samples = raw["audio"]
        n = self.observation_space["audio"].shape[0]
        audio = np.zeros((n, 4), dtype=np.float32)
        count = min(n, samples.shape[0])
        audio[:count] = samples[:count]
        obs = {
            "left": raw["left"], "right": raw["right"], "audio": audio,
            "audio_samples": np.array(count, dtype=np.int64),
            "joint_positions": raw["joint_positions"], "joint_velocities": raw["joint_velocities"],
            "zoom": np.array(raw["zoom"], dtype=np.float64),
        }
        info = {k: raw[k] for k in ("t", "frame_t", "new_frame", "audio_first_sample", "focus",
                                    "keys", "truth", "last_sounded", "gaze_object", "moving",
                                    "events")}
        # Only the fields the attention commanded (no NaN placeholders).
        info["paper_action"] = {name: float(v) for name, v in zip(_avsa.ACTION_NAMES, raw["paper_action"])
                                if not math.isnan(v)}
        info["focus_sequence"] = self._native().focus_sequence
        return obs, info

    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None) -> tuple[dict, dict]:
        """A new episode; returns ``(obs, info)``. ``options`` must be empty or None."""
        env = self._native()
        seed = _check_seed("seed", seed)
        if options:
            raise ValueError(f"reset(options=...): no options are supported, got {sorted(options)}")
        super().reset(seed=seed)
        if seed is not None:
            episode_seed = seed
        elif self._episodes == 0:
            # The first unseeded episode is the scenario's; np_random continues from that seed.
            episode_seed = self._seed
            if self._np_random is None:
                self.np_random = np.random.default_rng(self._seed)
                self._np_random_seed = self._seed
        else:
            episode_seed = int(self.np_random.integers(0, _MAX_SEED))
        raw = env.reset(episode_seed)
        self._episodes += 1
        self._last = raw
        obs, info = self._split(raw)
        info["seed"] = episode_seed
        if self.render_mode == "human":
            self._show()
        return obs, info

    def step(self, action: Any) -> tuple[dict, float, bool, bool, dict]:
        """Applies ``action``, runs the loop for ``step_s``; returns
        ``(obs, reward, terminated, truncated, info)``."""
        env = self._native()
        if action is None:
            action = np.full(7, math.nan)
        arr = np.asarray(action)
        if arr.dtype == object:
            raise ValueError("action: expected a float array of shape (7,), got objects")
        raw = env.step(arr)
        self._last = raw
        obs, info = self._split(raw)
        reward = float(self.reward_fn(obs, info))
        if self.render_mode == "human":
            self._show()
        return obs, reward, bool(raw["terminated"]), bool(raw["truncated"]), info

    def render(self) -> Optional[np.ndarray]:
        """``rgb_array``: the latest left and right images side by side (h, 2 w, 3); ``human``:
        the live view shows the latest frame (returns None); no render mode: None (nothing is
        rendered, as Gymnasium says). None before the first reset."""
        self._native()
        if self._last is None or self.render_mode is None:
            return None
        if self.render_mode == "human":
            self._show()
            return None
        return np.concatenate([self._last["left"], self._last["right"]], axis=1)

    @property
    def last_view(self) -> Optional[np.ndarray]:
        """``render_mode="human"``: the live view's latest picture, (H, W, 3) uint8 RGB, as the
        window shows it (both cameras with the perception, the map, the focus, the last 5 s of
        spectrogram and sound directions); None before the loop's first frame or otherwise."""
        return None if self._last is None else self._last.get("view")

    def _show(self) -> None:
        if self._view is None:
            self._view = _avsa._View("avsa: " + self.scenario.name)
        picture = self.last_view
        if picture is None:  # at reset, before the loop's first frame: the cameras
            picture = np.concatenate([self._last["left"], self._last["right"]], axis=1)
        self._view.show(picture)

    def close(self) -> None:
        """Frees the simulator and the view; later calls raise RuntimeError."""
        self._env = None
        self._view = None
        self._last = None


class PaperPolicy:
    """The paper's selective attention and gaze (Fig. 10): the gaze its attention asked for in
    the last step. With it, an episode reaches the focus sequence of ``avsa run``."""

    def __call__(self, obs: dict, info: dict) -> np.ndarray:
        del obs
        action = np.full(7, math.nan)
        for i, name in enumerate(_avsa.ACTION_NAMES):
            if name in info["paper_action"]:
                action[i] = info["paper_action"][name]
        return action

    act = __call__


class RandomPolicy:
    """Uniform random gaze within the action bounds, seeded (a baseline to compare against)."""

    def __init__(self, env: Env, seed: int = 0):
        self._rng = np.random.default_rng(seed)
        self._low = env.action_space.low
        self._high = env.action_space.high

    def __call__(self, obs: dict, info: dict) -> np.ndarray:
        del obs, info
        return self._rng.uniform(self._low, self._high)

    act = __call__


# The registered environments (gymnasium.make where gymnasium is installed, avsa.make always).
FLUTE_VIOLIN_ID = "avsa/FluteViolin-v0"


def _registered() -> dict:
    from . import _paths  # written by the build: where the scenarios are

    return {
        FLUTE_VIOLIN_ID: {
            "kwargs": {"scenario": os.path.join(_paths.SCENARIOS_DIR, "flute_violin.yaml"),
                       "size": (320, 240)},
            "max_episode_steps": 300,
        },
    }


class EnvSpec:
    """What ``avsa.make`` made (gymnasium.envs.registration.EnvSpec's fields)."""

    def __init__(self, id: str, kwargs: dict, max_episode_steps: Optional[int]):
        self.id = id
        self.entry_point = "avsa.env:Env"
        self.kwargs = kwargs
        self.max_episode_steps = max_episode_steps

    def __repr__(self) -> str:
        return f"EnvSpec(id={self.id!r}, max_episode_steps={self.max_episode_steps})"


def make(id: str, **kwargs: Any) -> Env:
    """An environment by its id (``"avsa/FluteViolin-v0"``: the flute/violin scenario at
    320 x 240, at most 300 steps). With gymnasium installed this is ``gymnasium.make(id)``
    (its TimeLimit and checkers around the Env); without it the Env itself, truncated at
    ``max_episode_steps`` as TimeLimit would, with ``spec`` set."""
    registry = _registered()
    if id not in registry:
        raise ValueError(f"make: unknown environment {id!r} (expected one of {sorted(registry)})")
    entry = registry[id]
    if gymnasium is not None:
        return gymnasium.make(id, **kwargs)
    args = dict(entry["kwargs"], **kwargs)
    steps = args.pop("max_episode_steps", entry["max_episode_steps"])
    env = Env(max_steps=steps, **args)
    env.spec = EnvSpec(id, dict(entry["kwargs"], **kwargs), steps)
    return env


def register() -> None:
    """Registers the environments with gymnasium (done on import where it is installed)."""
    if gymnasium is None:
        return
    for id, entry in _registered().items():
        if id not in gymnasium.registry:
            gymnasium.register(id=id, entry_point="avsa.env:Env", kwargs=entry["kwargs"],
                               max_episode_steps=entry["max_episode_steps"])


register()
