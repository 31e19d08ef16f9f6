#!/usr/bin/env python3
"""Sweeps a sound source's azimuth around the robot and plots the audition's direction error.

The flute/violin scenario with its timeline replaced: the violin alone plays for one second at
2 m, at the height of the ears (so its azimuth and the lateral angle that an ear pair measures
coincide), at azimuths from -80 to 80 degrees; the robot keeps its zero pose (every action
NaN). The onset events' azimuths are compared with the geometry.

    PYTHONPATH=build/release/python /usr/bin/python3 examples/direction_sweep.py --out sweep.png
"""
from __future__ import annotations

import argparse
import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # headless
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import avsa  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


def onset_azimuths(azimuth_deg: float, distance_cm: float, seed: int) -> list[float]:
    x = distance_cm * math.sin(math.radians(azimuth_deg))
    z = distance_cm * math.cos(math.radians(azimuth_deg))
    scenario = avsa.Scenario.load(ROOT / "scenarios" / "flute_violin.yaml", {
        "objects.violin.position_cm": [round(x, 3), 0.0, round(z, 3)],
        "timeline": [{"play": "violin"}, {"wait": 1.0}, {"stop": "violin"}, {"wait": 0.3}],
        "expect": {},
    })
    env = avsa.Env(scenario, seed=seed, size=(320, 240), vision=False)
    env.reset()
    found = []
    while True:
        _, _, terminated, truncated, info = env.step(np.full(7, np.nan))
        found += [e["azimuth_deg"] for e in info["events"]
                  if e["type"] == "audio_event" and e["kind"] == "onset"]
        if terminated or truncated:
            env.close()
            return found


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="direction_sweep.png", help="PNG to write")
    ap.add_argument("--step", type=float, default=10.0, help="azimuth step, degrees")
    ap.add_argument("--distance-cm", type=float, default=200.0)
    ap.add_argument("--seed", type=int, default=1)
    a = ap.parse_args()
    avsa.set_log_level("warning")
    azimuths = np.arange(-80.0, 80.0 + 1e-9, a.step)
    errors = []
    for az in azimuths:
        got = onset_azimuths(float(az), a.distance_cm, a.seed)
        err = got[0] - az if got else math.nan
        errors.append(err)
        print(f"azimuth {az:+6.1f} deg: onsets at {['%+.1f' % g for g in got]}, error {err:+.2f} deg")
    errors = np.array(errors)
    fig, ax = plt.subplots(figsize=(7, 3.5), dpi=120)
    ax.axhline(0.0, color="0.7", lw=0.8)
    ax.plot(azimuths, errors, "o-", color="tab:blue")
    ax.set_xlabel("source azimuth (deg, positive right)")
    ax.set_ylabel("onset direction error (deg)")
    ax.set_title(f"avsa audition: violin at {a.distance_cm / 100:.1f} m, robot at its zero pose")
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(a.out)
    print(f"wrote {a.out}; max |error| {np.nanmax(np.abs(errors)):.2f} deg, "
          f"missed {int(np.isnan(errors).sum())} of {len(errors)}")


if __name__ == "__main__":
    main()
