"""avsa: the audio-visual selective-attention testbed, from Python.

Perception on NumPy arrays (:class:`Audition`, :func:`analyse_wav`, :class:`CellModel`,
:func:`extract_graph`, :func:`recognise`, :func:`stereo_objects`), scenarios and closed-loop
runs (:class:`Scenario`, :func:`run`), and the loop as a Gymnasium-style environment
(:class:`Env`) with the paper's attention as its baseline policy (:class:`PaperPolicy`).
docs/python.md documents the API.

Errors in input (a file, a field, a parameter) raise :class:`AvsaError`, a ``ValueError`` whose
message is the one the ``avsa`` command line prints; wrong array shapes and dtypes raise
``ValueError`` naming the argument.
"""
from __future__ import annotations

import json
import os
import shutil
import tempfile
from typing import Any, Mapping, NamedTuple, Sequence, Union

from . import _avsa
from ._avsa import (
    ACTION_NAMES,
    JOINT_NAMES,
    AnalysisFrame,
    Audition,
    AudioEvent,
    AvsaError,
    CellModel,
    CellResult,
    Direction,
    Graph,
    ObjectModel,
    Peak,
    Pitch,
    Sound,
    analyse_wav,
    extract_graph,
    load_object_model,
    load_object_models,
    read_image,
    recognise,
    set_log_level,
    stereo_objects,
)
from .env import FLUTE_VIOLIN_ID, Env, EnvSpec, PaperPolicy, RandomPolicy, default_reward, make

__all__ = [
    "ACTION_NAMES", "FLUTE_VIOLIN_ID", "JOINT_NAMES", "AnalysisFrame", "Audition", "AudioEvent",
    "AvsaError", "CellModel", "CellResult", "Direction", "Env", "EnvSpec", "Graph", "ObjectModel",
    "PaperPolicy", "Peak", "Pitch", "RandomPolicy", "RunResult", "Scenario", "Sound",
    "analyse_wav", "default_reward", "extract_graph", "load_object_model", "load_object_models",
    "make", "read_image", "recognise", "run", "set_log_level", "stereo_objects",
]

PathLike = Union[str, "os.PathLike[str]"]


def _override_strings(overrides: Union[None, Mapping[str, Any], Sequence[str]]) -> list[str]:
    """``{"path": value}`` or ``["path=value", ...]`` as the CLI's ``--set PATH=VALUE``."""
    if overrides is None:
        return []
    if isinstance(overrides, Mapping):
        # JSON is YAML: a value keeps its type (numbers, lists, strings) in the scenario file.
        return [f"{k}={json.dumps(v)}" for k, v in overrides.items()]
    if isinstance(overrides, (str, bytes)):
        raise ValueError("overrides: expected a mapping or a list of 'PATH=VALUE' strings, got a string")
    return [str(s) for s in overrides]


class Scenario:
    """A scenario file, checked (docs/scenario-format.md).

    ``Scenario.load(path, overrides)`` reads it; ``overrides`` changes fields as ``avsa run
    --set`` does: a mapping ``{"objects.flute.position_cm": [-100, -39, 183]}`` or a list of
    ``"PATH=VALUE"`` strings (VALUE is YAML).
    """

    def __init__(self, native: _avsa.Scenario, overrides: list[str]):
        self._native = native
        self.overrides = overrides

    @classmethod
    def load(cls, path: PathLike,
             overrides: Union[None, Mapping[str, Any], Sequence[str]] = None) -> "Scenario":
        sets = _override_strings(overrides)
        return cls(_avsa.Scenario._load(os.fspath(path), sets), sets)

    def with_overrides(self, overrides: Union[Mapping[str, Any], Sequence[str]]) -> "Scenario":
        """The same file with more overrides (applied after this scenario's own)."""
        return Scenario.load(self.file, self.overrides + _override_strings(overrides))

    file = property(lambda self: self._native.file, doc="the scenario file")
    name = property(lambda self: self._native.name, doc="the scenario's name")
    seed = property(lambda self: self._native.seed, doc="its seed")
    frame_rate_hz = property(lambda self: self._native.frame_rate_hz, doc="camera frame rate")
    audio_block_s = property(lambda self: self._native.audio_block_s, doc="the loop's tick")
    image_size = property(lambda self: self._native.image_size, doc="(width, height)")
    objects = property(lambda self: self._native.objects, doc="object names")
    expected_focus_sequence = property(lambda self: self._native.expected_focus_sequence,
                                       doc="the focus at each key that the file expects")

    def __repr__(self) -> str:
        return f"Scenario({self.file!r}, name={self.name!r}, seed={self.seed})"


class RunResult(NamedTuple):
    """What :func:`run` returns: summary.json's content, events.jsonl's lines, the directory."""

    summary: dict
    events: list
    out: Union[str, None]


def run(scenario: Union[Scenario, PathLike], seed: Union[int, None] = None,
        out: Union[PathLike, None] = None, *, size: Union[tuple[int, int], None] = None,
        frame_rate: Union[float, None] = None, every_frame: bool = False, audio: bool = True,
        vision: bool = True, cancellation: bool = True, until_key: Union[str, None] = None,
        video: Union[bool, None] = None) -> RunResult:
    """Runs a scenario's closed loop in simulation, as ``avsa run`` does.

    With ``out``, the usual run directory is written there (atomically; ``video`` defaults to
    True); without it the run goes to a temporary directory that is removed. Returns
    ``RunResult(summary, events, out)``; ``summary["passed"]`` says whether the scenario's
    expectations held (the CLI's exit status 2 is not an exception here).
    """
    sc = scenario if isinstance(scenario, Scenario) else Scenario.load(scenario)
    tmp = None if out is not None else tempfile.mkdtemp(prefix="avsa_run_")
    target = os.fspath(out) if out is not None else os.path.join(tmp, "run")
    options = {
        "seed": seed, "out": target, "size": size, "frame_rate": frame_rate,
        "every_frame": every_frame, "audio": audio, "vision": vision,
        "cancellation": cancellation, "until_key": until_key,
        "video": (out is not None) if video is None else video,
    }
    try:
        summary = _avsa._run(sc._native, options)
        with open(os.path.join(target, "events.jsonl"), encoding="utf-8") as f:
            events = [json.loads(line) for line in f if line.strip()]
    finally:
        if tmp is not None:
            shutil.rmtree(tmp, ignore_errors=True)
    return RunResult(summary, events, None if out is None else target)
