#!/usr/bin/env python3
"""The Python layer's cost: avsa.Env steps (with avsa.PaperPolicy) against the same steps driven
from C++ (the environment's core with the paper's gaze fed back, no Python between steps), and
two environments in two threads against one after the other. Ratios from one run on one machine.

    PYTHONPATH=build/release/python /usr/bin/python3 bench/python_env.py [--steps 100] [--size 320x240]
"""
from __future__ import annotations

import argparse
import threading
import time
from pathlib import Path

import avsa

ROOT = Path(__file__).resolve().parents[1]


def python_steps(env: avsa.Env, steps: int) -> float:
    policy = avsa.PaperPolicy()
    start = time.perf_counter()
    obs, info = env.reset()
    for _ in range(steps):
        obs, _, terminated, truncated, info = env.step(policy(obs, info))
        if terminated or truncated:
            break
    return time.perf_counter() - start


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", default=str(ROOT / "scenarios" / "flute_violin.yaml"))
    ap.add_argument("--steps", type=int, default=100)
    ap.add_argument("--size", default="320x240")
    ap.add_argument("--repeats", type=int, default=5)
    a = ap.parse_args()
    w, h = (int(v) for v in a.size.split("x"))
    avsa.set_log_level("warning")
    env = avsa.Env(a.scenario, size=(w, h))
    # Alternate the two so that a slow phase of the machine hits both alike; best of repeats.
    native, py = [], []
    for _ in range(a.repeats):
        native.append(env._env._native_steps(a.steps))
        py.append(python_steps(env, a.steps))
    n, p = min(native), min(py)
    print(f"{a.steps} steps of {env.step_s:.3f} s at {w}x{h} (reset included), best of {a.repeats}:")
    print(f"  C++ loop    {n:7.3f} s  ({1000 * n / a.steps:6.2f} ms per step)")
    print(f"  avsa.Env    {p:7.3f} s  ({1000 * p / a.steps:6.2f} ms per step)")
    print(f"  Python cost {100 * (p / n - 1):+6.2f} %  (ratio {p / n:.4f}; budget +5 %)")

    def one():
        python_steps(avsa.Env(a.scenario, size=(w, h)), a.steps)

    start = time.perf_counter()
    one()
    one()
    sequential = time.perf_counter() - start
    threads = [threading.Thread(target=one) for _ in range(2)]
    start = time.perf_counter()
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    parallel = time.perf_counter() - start
    print(f"two environments: one after the other {sequential:.3f} s, in two threads "
          f"{parallel:.3f} s (speed-up {sequential / parallel:.2f}x)")


if __name__ == "__main__":
    main()
