"""The example under examples/ runs and its figure holds the audition's accuracy claim."""
from __future__ import annotations

import os
import re
import subprocess
import sys

from conftest import ROOT


def test_direction_sweep_example_writes_its_plot(scratch):
    png = scratch / "sweep.png"
    proc = subprocess.run(
        [sys.executable, str(ROOT / "examples" / "direction_sweep.py"), "--out", str(png),
         "--step", "40"], capture_output=True, text=True, env=os.environ.copy(), check=False)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    m = re.search(r"max \|error\| ([0-9.]+) deg, missed (\d+) of (\d+)", proc.stdout)
    assert m, proc.stdout
    # Five azimuths (-80 to 80 by 40), each heard; every onset within the scenario suite's audio
    # bound of 5 degrees.
    assert (int(m.group(2)), int(m.group(3))) == (0, 5)
    assert float(m.group(1)) < 5.0
