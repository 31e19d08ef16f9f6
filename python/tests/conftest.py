"""Shared fixtures: the CLI whose outputs the bindings must reproduce, the source tree, and a
scratch directory per test."""
from __future__ import annotations

import json
import os
import subprocess
from pathlib import Path

import pytest

ROOT = Path(os.environ.get("AVSA_ROOT", Path(__file__).resolve().parents[2]))
CLI = os.environ.get("AVSA_CLI", str(ROOT / "build" / "release" / "tools" / "avsa"))
SCENE = ROOT / "models" / "flute_violin.xml"
FLUTE_VIOLIN = ROOT / "scenarios" / "flute_violin.yaml"


class CliResult:
    def __init__(self, proc: subprocess.CompletedProcess):
        self.status = proc.returncode
        self.output = proc.stdout + proc.stderr


def avsa_cli(*args: str) -> CliResult:
    """Runs the avsa command line; returns its status and its output (stdout + stderr)."""
    proc = subprocess.run([CLI, *map(str, args)], capture_output=True, text=True, check=False)
    return CliResult(proc)


def read_json(path: Path):
    with open(path, encoding="utf-8") as f:
        return json.load(f)


@pytest.fixture()
def scratch(tmp_path: Path) -> Path:
    return tmp_path


@pytest.fixture(scope="session")
def rendered(tmp_path_factory) -> dict:
    """The flute/violin scene from the robot at a pose that sees the violin: the left and right
    images and the cameras' file (avsa render), rendered once per session."""
    d = tmp_path_factory.mktemp("rendered")
    pose = ["--size", "640x480", "--joint", "body_yaw=-8", "--joint", "neck_tilt=-11"]
    r = avsa_cli("render", SCENE, "--stereo", *pose, "--out", d / "st.png", "--info", d / "st.json")
    assert r.status == 0, r.output
    for cam in ("left", "right"):
        r = avsa_cli("render", SCENE, "--camera", cam, *pose, "--out", d / f"{cam}.png")
        assert r.status == 0, r.output
    return {"dir": d, "left": d / "left.png", "right": d / "right.png", "cameras": d / "st.json"}
