"""Type stubs of avsa's compiled core (python/src/module.cpp)."""
from __future__ import annotations

from typing import Any, Optional, Sequence, Union
import os

import numpy as np
import numpy.typing as npt

ACTION_NAMES: list[str]
JOINT_NAMES: list[str]

class AvsaError(ValueError):
    """Bad input: the message names the file, the line, the field and what was expected."""

def set_log_level(level: str) -> None:
    """spdlog's level for the library's messages: trace, debug, info, warning, error, critical, off."""

class Peak:
    f_hz: float
    amplitude: float
    phase_left: float
    phase_right: float
    level_left: float
    level_right: float

class Direction:
    h_alpha_deg: float
    theta_deg: float
    confidence: float
    harmonics_used: int

class Pitch:
    f0_hz: float
    harmonic_numbers: list[int]
    harmonics: list[Peak]
    fundamental_present: bool
    direction: Optional[Direction]

class AnalysisFrame:
    t: float
    peaks: list[Peak]
    pitches: list[Pitch]
    burst_subbands: int
    motors_active: bool
    power_db: npt.NDArray[np.float32]

class AudioEvent:
    type: str
    t: float
    sound: int
    f0_hz: float
    broadband: bool
    h_alpha_deg: float
    azimuth_world_deg: float | None

class Sound:
    id: int
    f0_hz: float
    broadband: bool
    harmonic_numbers: list[int]
    onset_s: float
    offset_s: float
    h_alpha_deg: float
    confidence: float
    ended: bool
    direction_track: list[tuple[float, float]]
    world_direction_track: list[tuple[float, float]]
    azimuth_world_deg: float | None

class Audition:
    """The streaming audition (Sect. 3.4 and 7); keyword arguments set AuditionParameters."""
    def __init__(self, **params: Any) -> None: ...
    def feed(self, block: npt.NDArray[np.float32], motors_active: bool = False,
             head_yaw_deg: float | None = None
             ) -> tuple[list[AnalysisFrame], list[AudioEvent]]:
        """Feeds an (n, 4) float32 block (ext left, ext right, int left, int right), contiguous
        with the previous one; returns the frames it completed and the events since the last
        call. With the head's yaw (degrees, positive left) directions are also kept in the
        world frame (Sound.world_direction_track, AudioEvent.azimuth_world_deg)."""
    def finish(self) -> list[AudioEvent]:
        """Ends the stream: open sounds get their offsets (returned)."""
    @property
    def sounds(self) -> list[Sound]: ...
    @property
    def cancellation_db(self) -> float: ...
    @property
    def samples(self) -> int: ...
    @property
    def invalid_samples(self) -> int:
        """Samples that were NaN, Inf (replaced by 0) or beyond +-1 (limited)."""

def analyse_wav(path: str, motor_log: str = "", head: str = "sphere", mic_spacing: float = 0.18,
                cancellation: bool = True) -> dict[str, Any]:
    """``avsa audio FILE --json``'s content for a four-channel 48 kHz WAV."""

class CellResult:
    @property
    def corners(self) -> np.ndarray:
        """Structured array with fields x, y, strength, scale (float64), strongest first."""
    @property
    def c_avg(self) -> npt.NDArray[np.float32]: ...
    @property
    def e_avg(self) -> npt.NDArray[np.float32]: ...
    @property
    def c_per_scale(self) -> list[npt.NDArray[np.float32]]: ...
    @property
    def e_per_scale(self) -> list[npt.NDArray[np.float32]]: ...

class CellModel:
    """The cortical cell model (Sect. 4); keyword arguments set CellModelParameters."""
    def __init__(self, **params: Any) -> None: ...
    def process(self, image: npt.NDArray[np.uint8], per_scale: bool = False) -> CellResult:
        """``image``: (h, w, 3) RGB or (h, w) grey uint8."""
    @property
    def corner_threshold(self) -> float: ...

class Graph:
    @property
    def vertices(self) -> npt.NDArray[np.float64]: ...
    @property
    def vertex_types(self) -> list[int]: ...
    @property
    def edges(self) -> list[dict[str, Any]]: ...
    @property
    def polygons(self) -> list[npt.NDArray[np.float64]]: ...

def extract_graph(cells: CellResult, model: CellModel) -> Graph: ...

class ObjectModel:
    name: str
    @property
    def vertices(self) -> npt.NDArray[np.float64]: ...

def load_object_models(directory: str) -> list[ObjectModel]: ...
def load_object_model(path: str) -> ObjectModel: ...
def recognise(graph: Graph, models: Sequence[ObjectModel]) -> list[dict[str, Any]]: ...
def stereo_objects(left: npt.NDArray[np.uint8], right: npt.NDArray[np.uint8],
                   cameras: Union[str, os.PathLike[str], dict[str, Any]],
                   models: Sequence[ObjectModel] = ..., grey: bool = False) -> dict[str, Any]:
    """``avsa vision --stereo LEFT RIGHT --cameras FILE --json``'s content."""
def read_image(path: str) -> npt.NDArray[np.uint8]: ...

class Scenario:
    @staticmethod
    def _load(path: str, overrides: list[str]) -> Scenario: ...
    file: str
    name: str
    seed: int
    frame_rate_hz: float
    audio_block_s: float
    image_size: tuple[int, int]
    objects: list[str]
    timeline_length: int
    expected_focus_sequence: list[str]

def _run(scenario: Scenario, options: dict[str, Any]) -> dict[str, Any]: ...

class _Environment:
    def __init__(self, scenario: Scenario, options: dict[str, Any], step_s: float,
                 max_steps: int, view: bool = False) -> None: ...
    def reset(self, seed: Optional[int] = None) -> dict[str, Any]: ...
    def step(self, action: npt.NDArray[np.float64]) -> dict[str, Any]: ...
    def action_bounds(self) -> list[tuple[float, float]]: ...
    def joint_bounds(self) -> list[tuple[float, float]]: ...
    samples_per_step: int
    step_s: float
    steps: int
    focus_sequence: list[str]
    image_size: tuple[int, int]
    def _native_steps(self, steps: int) -> float: ...

class _View:
    def __init__(self, title: str) -> None: ...
    def show(self, image: npt.NDArray[np.uint8]) -> None: ...
