"""The environment: the Gymnasium API, determinism for a seed, the paper's policy reaching
avsa run's focus sequence, actions checked, two environments in two threads, the GIL released."""
from __future__ import annotations

import hashlib
import math
import sys
import threading

import numpy as np
import pytest

import avsa
from conftest import FLUTE_VIOLIN

SMALL = {"size": (160, 120)}


def digest(obs, reward, info):
    h = hashlib.sha256()
    for k in ("left", "right", "audio", "joint_positions", "joint_velocities", "zoom"):
        h.update(np.ascontiguousarray(obs[k]).tobytes())
    h.update(repr((reward, obs["events"], info["focus"], info["keys"], info["t"])).encode())
    return h.hexdigest()


def rollout(env, policy, steps, seed=None):
    obs, info = env.reset(seed=seed)
    out = [digest(obs, 0.0, info)]
    for _ in range(steps):
        obs, reward, terminated, truncated, info = env.step(policy(obs, info))
        out.append(digest(obs, reward, info))
        if terminated or truncated:
            break
    return out


def test_spaces_describe_the_observations():
    env = avsa.Env(FLUTE_VIOLIN, **SMALL)
    obs, info = env.reset()
    space = env.observation_space
    for k in ("left", "right"):
        assert obs[k].shape == space[k]["shape"] == (120, 160, 3) and obs[k].dtype == np.uint8
    assert obs["joint_positions"].shape == space["joint_positions"]["shape"]
    assert space["joint_positions"]["names"] == avsa.JOINT_NAMES
    a = env.action_space
    assert a["shape"] == (7,) and a["names"] == avsa.ACTION_NAMES
    # The joint limits of models/sig.xml: body yaw +-90 degrees, zoom 1 to 3.
    assert a["low"][0] == pytest.approx(-math.pi / 2) and a["high"][0] == pytest.approx(math.pi / 2)
    assert (a["low"][6], a["high"][6]) == (1.0, 3.0)
    # One step is one camera frame period (10 Hz): 4800 samples of 4 channels, one new frame.
    obs, reward, terminated, truncated, info = env.step(np.full(7, np.nan))
    assert env.step_s == pytest.approx(0.1)
    assert obs["audio"].shape == (4800, 4) and obs["audio"].dtype == np.float32
    assert info["audio_first_sample"] == 0 and info["new_frame"]
    assert info["t"] == pytest.approx(0.1)
    obs, *_ , info = env.step(np.full(7, np.nan))
    assert info["audio_first_sample"] == 4800
    assert not terminated and not truncated and reward in (0.0, 1.0)


def test_deterministic_for_a_seed_over_200_steps():
    env = avsa.Env(FLUTE_VIOLIN, step_s=0.05, **SMALL)
    a = rollout(env, avsa.RandomPolicy(env, seed=5), 200, seed=11)
    b = rollout(avsa.Env(FLUTE_VIOLIN, step_s=0.05, **SMALL), avsa.RandomPolicy(env, seed=5), 200,
                seed=11)
    assert len(a) == 201  # the flute/violin timeline lasts longer than 10 s
    assert a == b
    # Another seed changes the microphones' noise, so the observations differ.
    c = rollout(avsa.Env(FLUTE_VIOLIN, step_s=0.05, **SMALL), avsa.RandomPolicy(env, seed=5), 20,
                seed=12)
    assert c[1:] != a[1:21]


def test_paper_policy_reaches_the_focus_sequence_of_avsa_run():
    sc = avsa.Scenario.load(FLUTE_VIOLIN)
    env = avsa.Env(sc, size=(320, 240))
    policy = avsa.PaperPolicy()
    obs, info = env.reset()
    total, steps, keys = 0.0, 0, []
    while True:
        obs, reward, terminated, truncated, info = env.step(policy(obs, info))
        total += reward
        steps += 1
        keys += info["keys"]
        if terminated or truncated:
            break
    assert terminated and not truncated
    assert env.focus_sequence == sc.expected_focus_sequence
    assert [f for _, f in keys] == sc.expected_focus_sequence
    assert env.focus_sequence == avsa.run(sc, size=(320, 240)).summary["focus_sequence"]
    # The default reward: the robot looks at the last object heard for most of the episode.
    assert total > 0.5 * steps
    # Once ended, an episode takes no more steps.
    with pytest.raises(avsa.AvsaError, match="call reset"):
        env.step(np.full(7, np.nan))


def test_a_policy_that_never_moves_earns_less():
    # Staying at the zero pose: the violin is in view, the flute never is; the paper's policy
    # turns to each sound, so it must earn more of the default reward.
    env = avsa.Env(FLUTE_VIOLIN, **SMALL)
    def returns(policy):
        obs, info = env.reset()
        total = 0.0
        while True:
            obs, r, term, trunc, info = env.step(policy(obs, info))
            total += r
            if term or trunc:
                return total
    still = returns(lambda obs, info: np.zeros(7) + np.array([0, 0, 0, 0, 0, 0, 1.0]))
    paper = returns(avsa.PaperPolicy())
    assert paper > still


def test_actions_and_options_are_checked():
    env = avsa.Env(FLUTE_VIOLIN, max_steps=3, **SMALL)
    with pytest.raises(avsa.AvsaError, match="reset"):
        env.step(np.full(7, np.nan))
    env.reset()
    with pytest.raises(ValueError, match=r"^action: expected a float array of shape \(7,\).*shape \(6,\)"):
        env.step(np.zeros(6))
    with pytest.raises(ValueError, match=r"^action: .*got <U4 array of shape \(\)"):
        env.step("left")
    with pytest.raises(avsa.AvsaError, match=r"action\[0\] \(body_yaw\): 3\.0+ is outside"):
        env.step(np.array([3.0] + [np.nan] * 6))
    with pytest.raises(avsa.AvsaError, match=r"action\[6\] \(zoom\)"):
        env.step(np.array([np.nan] * 6 + [0.5]))
    # A valid action moves the joint towards it.
    for _ in range(2):
        obs, r, term, trunc, info = env.step(np.array([0.3] + [np.nan] * 6))
    assert obs["joint_positions"][0] > 0.05
    obs, r, term, trunc, info = env.step(np.full(7, np.nan))
    assert trunc and not term  # max_steps = 3
    with pytest.raises(ValueError, match="unknown option"):
        avsa.Env(FLUTE_VIOLIN, colour=True)
    with pytest.raises(avsa.AvsaError, match="step_s"):
        avsa.Env(FLUTE_VIOLIN, step_s=-1)
    with pytest.raises(ValueError, match="reward"):
        avsa.Env(FLUTE_VIOLIN, reward=3)
    with pytest.raises(ValueError, match="options"):
        env.reset(options={"x": 1})


def test_custom_reward_is_called_with_obs_and_info():
    seen = []
    def reward(obs, info):
        seen.append((obs["audio"].shape[0], info["t"]))
        return -2.5
    env = avsa.Env(FLUTE_VIOLIN, reward=reward, **SMALL)
    env.reset()
    _, r, *_ = env.step(np.full(7, np.nan))
    assert r == -2.5 and seen == [(4800, pytest.approx(0.1))]


def test_two_environments_in_two_threads_match_sequential_runs():
    steps = 40
    sequential = [rollout(avsa.Env(FLUTE_VIOLIN, **SMALL), avsa.PaperPolicy(), steps, seed=s)
                  for s in (1, 2)]
    results = {}

    def worker(seed):
        env = avsa.Env(FLUTE_VIOLIN, **SMALL)  # reset binds it to this thread
        results[seed] = rollout(env, avsa.PaperPolicy(), steps, seed=seed)

    threads = [threading.Thread(target=worker, args=(s,)) for s in (1, 2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert [results[1], results[2]] == sequential


def test_long_calls_release_the_gil():
    # With a switch interval of 100 s the interpreter never takes the GIL from a thread that
    # holds it; the counting thread can run during env.reset() and the steps only if they let
    # the GIL go.
    env = avsa.Env(FLUTE_VIOLIN, **SMALL)
    count = 0
    stop = False

    def counter():
        nonlocal count
        while not stop:
            count += 1
            threading.Event().wait(0.0005)  # waits release the GIL

    old = sys.getswitchinterval()
    t = threading.Thread(target=counter)
    t.start()
    try:
        sys.setswitchinterval(100.0)
        before = count
        env.reset()
        for _ in range(5):
            env.step(np.full(7, np.nan))
        during = count - before
    finally:
        sys.setswitchinterval(old)
        stop = True
        t.join()
    assert during >= 1
