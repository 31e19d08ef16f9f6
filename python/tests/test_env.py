"""The environment: each rule of Gymnasium's environment checker (gymnasium/utils/env_checker.py
and passive_env_checker.py) that applies, checked here because gymnasium is not a Debian
package; determinism for a seed; the paper's policy reaching avsa run's focus sequence; actions
and arguments checked; two environments in two threads; the GIL released."""
from __future__ import annotations

import copy
import hashlib
import inspect
import math
import os
import sys
import threading

import numpy as np
import pytest

import avsa
from avsa import spaces as fallback_spaces
from conftest import FLUTE_VIOLIN

# The size the shipped scenario keeps its foci at (docs/python.md, "Image size"); the tests
# run the perception where it works.
SIZE = {"size": (320, 240)}


def equivalent(a, b) -> bool:
    """Gymnasium's data_equivalence, exactly: the same types and keys, arrays of the same shape,
    dtype and values (a NaN is not equal to itself, as there)."""
    if type(a) is not type(b):
        return False
    if isinstance(a, dict):
        return a.keys() == b.keys() and all(equivalent(a[k], b[k]) for k in a)
    if isinstance(a, (tuple, list)):
        return len(a) == len(b) and all(equivalent(x, y) for x, y in zip(a, b))
    if isinstance(a, np.ndarray):
        return a.shape == b.shape and a.dtype == b.dtype and bool(np.all(a == b))
    return bool(a == b)


def digest(obs, reward, info):
    h = hashlib.sha256()
    for k in ("left", "right", "audio", "audio_samples", "joint_positions", "joint_velocities", "zoom"):
        h.update(np.ascontiguousarray(obs[k]).tobytes())
    h.update(repr((reward, info["events"], info["focus"], info["keys"], info["t"])).encode())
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


# --- Gymnasium's rules ---------------------------------------------------------------------------

def test_spaces_are_gymnasium_spaces_that_describe_the_robot():
    env = avsa.Env(FLUTE_VIOLIN, **SIZE)
    space = env.observation_space
    box = type(env.action_space)
    assert box.__name__ == "Box" and type(space).__name__ == "Dict"
    assert set(space.keys()) == {"left", "right", "audio", "audio_samples", "joint_positions",
                                 "joint_velocities", "zoom"}
    for k in ("left", "right"):
        assert space[k].shape == (240, 320, 3) and space[k].dtype == np.uint8
        assert space[k].low.min() == 0 and space[k].high.max() == 255
    # One step is one camera frame period (10 Hz): at most 4800 samples of 4 channels.
    assert space["audio"].shape == (4800, 4) and space["audio"].dtype == np.float32
    assert space["audio_samples"].shape == () and space["audio_samples"].high == 4800
    a = env.action_space
    assert a.shape == (7,) and a.dtype == np.float64 and len(avsa.ACTION_NAMES) == 7
    # The joint limits of models/sig.xml: body yaw +-90 degrees, zoom 1 to 3.
    assert a.low[0] == pytest.approx(-math.pi / 2) and a.high[0] == pytest.approx(math.pi / 2)
    assert (a.low[6], a.high[6]) == (1.0, 3.0)
    assert np.all(a.low <= a.high)
    assert space["joint_positions"].low[0] == pytest.approx(-math.pi / 2 - 0.1)
    assert env.metadata["render_modes"] == ["rgb_array", "human"]
    assert env.metadata["render_fps"] == 10
    assert env.unwrapped is env and env.spec is None and env.render_mode is None


def test_reset_and_step_have_gymnasium_signatures_and_return_types():
    # check_reset_return_type, check_reset_options, env_reset/step_passive_checker.
    params = inspect.signature(avsa.Env.reset).parameters
    assert params["seed"].default is None and params["options"].default is None
    assert params["seed"].kind is inspect.Parameter.KEYWORD_ONLY
    env = avsa.Env(FLUTE_VIOLIN, **SIZE)
    result = env.reset(options={})
    assert isinstance(result, tuple) and len(result) == 2
    obs, info = result
    assert isinstance(info, dict) and obs in env.observation_space
    assert int(obs["audio_samples"]) == 0 and not obs["audio"].any()  # nothing read yet
    for k, sub in env.observation_space.items():
        assert isinstance(obs[k], np.ndarray) and obs[k].dtype == sub.dtype, k
    result = env.step(env.action_space.sample())
    assert isinstance(result, tuple) and len(result) == 5
    obs, reward, terminated, truncated, info = result
    assert obs in env.observation_space
    assert type(reward) is float and reward in (0.0, 1.0)
    assert type(terminated) is bool and type(truncated) is bool and not terminated and not truncated
    assert isinstance(info, dict)
    assert int(obs["audio_samples"]) == 4800 and info["audio_first_sample"] == 0
    assert info["t"] == pytest.approx(0.1) and info["new_frame"]
    # The buffer past the step's samples is zeros; the samples themselves are not all zero.
    assert np.abs(obs["audio"][:4800]).max() > 0
    _, _, _, _, info = env.step(np.full(7, np.nan))
    assert info["audio_first_sample"] == 4800


def test_info_has_no_nan_placeholders():
    env = avsa.Env(FLUTE_VIOLIN, **SIZE)
    obs, info = env.reset(seed=3)
    policy = avsa.PaperPolicy()
    commanded = 0
    for _ in range(40):
        obs, _, _, _, info = env.step(policy(obs, info))
        pa = info["paper_action"]
        assert set(pa) <= set(avsa.ACTION_NAMES)
        assert all(isinstance(v, float) and math.isfinite(v) for v in pa.values())
        commanded += bool(pa)
        # Nothing anywhere in info is NaN (data_equivalence would call it unequal to itself).
        stack = [info]
        while stack:
            x = stack.pop()
            if isinstance(x, dict):
                stack += list(x.values())
            elif isinstance(x, (list, tuple)):
                stack += list(x)
            elif isinstance(x, float):
                assert not math.isnan(x)
    assert commanded > 0  # the attention turned the head in these 4 s


def test_reset_seed_determinism_as_the_checker_tests_it():
    # check_reset_seed_determinism, step by step.
    env = avsa.Env(FLUTE_VIOLIN, **SIZE)
    obs_1, _ = env.reset(seed=123)
    assert env.unwrapped._np_random is not None
    rng_1 = copy.deepcopy(env.unwrapped._np_random)
    obs_2, info_2 = env.reset()
    obs_3, _ = env.reset(seed=123)
    rng_3 = copy.deepcopy(env.unwrapped._np_random)
    obs_4, info_4 = env.reset()
    for o in (obs_1, obs_2, obs_3, obs_4):
        assert o in env.observation_space
    assert equivalent(obs_1, obs_3) and equivalent(obs_2, obs_4)
    assert rng_1.bit_generator.state == rng_3.bit_generator.state
    env.reset(seed=456)
    assert env.unwrapped._np_random.bit_generator.state != rng_1.bit_generator.state
    # The unseeded episode after seed 123 continues np_random's stream: its seed is drawn, the
    # same both times, not 123.
    assert info_2["seed"] == info_4["seed"] != 123
    assert info_2["seed"] == int(np.random.default_rng(123).integers(0, 2**53))


def test_unseeded_episodes_differ_and_the_first_is_the_scenarios():
    env = avsa.Env(FLUTE_VIOLIN, **SIZE)
    seeds = []
    first = None
    for _ in range(3):
        obs, info = env.reset()
        seeds.append(info["seed"])
        obs, *_ = env.step(np.full(7, np.nan))
        if first is None:
            first = obs["audio"].copy()
        else:
            assert not np.array_equal(obs["audio"], first)  # another microphone noise
    assert seeds[0] == avsa.Scenario.load(FLUTE_VIOLIN).seed
    assert len(set(seeds)) == 3
    # A new environment repeats the sequence.
    again = avsa.Env(FLUTE_VIOLIN, **SIZE)
    assert [again.reset()[1]["seed"] for _ in range(3)] == seeds


def test_step_determinism_as_the_checker_tests_it():
    # check_step_determinism: the same seed and action give equivalent obs, reward, terminated
    # and info; np_random is not touched by step; one step does not truncate.
    env = avsa.Env(FLUTE_VIOLIN, **SIZE)
    env.action_space.seed(123)
    action = env.action_space.sample()
    assert action in env.action_space
    env.reset(seed=123)
    r0 = env.step(action)
    rng = env.unwrapped._np_random
    saved = copy.deepcopy(rng)
    env.reset(seed=123)
    r1 = env.step(action)
    assert rng.bit_generator.state == saved.bit_generator.state
    assert equivalent(r0[0], r1[0]) and equivalent(r0[1], r1[1])
    assert r0[2] is r1[2] and r0[3] is False and r1[3] is False
    assert equivalent(r0[4], r1[4])


def test_deterministic_for_a_seed_over_200_steps():
    env = avsa.Env(FLUTE_VIOLIN, step_s=0.05, **SIZE)
    a = rollout(env, avsa.RandomPolicy(env, seed=5), 200, seed=11)
    b = rollout(avsa.Env(FLUTE_VIOLIN, step_s=0.05, **SIZE), avsa.RandomPolicy(env, seed=5), 200,
                seed=11)
    assert len(a) == 201  # the flute/violin timeline lasts longer than 10 s
    assert a == b
    # Another seed changes the microphones' noise, so the observations differ.
    c = rollout(avsa.Env(FLUTE_VIOLIN, step_s=0.05, **SIZE), avsa.RandomPolicy(env, seed=5), 20,
                seed=12)
    assert c[1:] != a[1:21]


def test_observations_stay_in_their_space_for_a_whole_random_episode():
    env = avsa.Env(FLUTE_VIOLIN, step_s=0.25, **SIZE)
    env.action_space.seed(7)
    obs, _ = env.reset(seed=7)
    steps = 0
    while True:
        assert obs in env.observation_space
        obs, _, terminated, truncated, _ = env.step(env.action_space.sample())
        steps += 1
        if terminated or truncated:
            break
    assert obs in env.observation_space
    assert steps >= 50  # the timeline's 14 s and more at 0.25 s a step


def test_render_modes():
    env = avsa.Env(FLUTE_VIOLIN, render_mode="rgb_array", **SIZE)
    assert env.render() is None  # before the first reset
    obs, _ = env.reset(seed=1)
    frame = env.render()
    assert frame.shape == (240, 640, 3) and frame.dtype == np.uint8
    assert np.array_equal(frame[:, :320], obs["left"]) and np.array_equal(frame[:, 320:], obs["right"])
    # No render mode: nothing is rendered (gymnasium's passive checker expects None).
    plain = avsa.Env(FLUTE_VIOLIN, **SIZE)
    plain.reset(seed=1)
    assert plain.render() is None
    with pytest.raises(ValueError, match=r"^render_mode: expected None, 'rgb_array' or 'human', got 'ansi'"):
        avsa.Env(FLUTE_VIOLIN, render_mode="ansi")


def test_close_frees_the_simulator_and_later_calls_raise():
    env = avsa.Env(FLUTE_VIOLIN, render_mode="rgb_array", **SIZE)
    env.reset(seed=1)
    env.close()
    env.close()  # closing twice is allowed (the checker's close check)
    for call in (lambda: env.reset(), lambda: env.step(np.full(7, np.nan)), env.render):
        with pytest.raises(RuntimeError, match="closed"):
            call()
    with avsa.Env(FLUTE_VIOLIN, **SIZE) as scoped:
        scoped.reset(seed=1)
    with pytest.raises(RuntimeError, match="closed"):
        scoped.step(np.full(7, np.nan))


def test_make_registers_flute_violin_with_a_time_limit():
    env = avsa.make("avsa/FluteViolin-v0", max_episode_steps=3)
    assert env.spec.id == "avsa/FluteViolin-v0" and env.spec.max_episode_steps == 3
    assert env.observation_space["left"].shape == (240, 320, 3)
    env.reset(seed=2)
    truncated = [env.step(np.full(7, np.nan))[3] for _ in range(3)]
    assert truncated == [False, False, True]
    full = avsa.make("avsa/FluteViolin-v0")
    assert full.spec.max_episode_steps == 300
    with pytest.raises(ValueError, match=r"^make: unknown environment 'avsa/Nothing-v0'"):
        avsa.make("avsa/Nothing-v0")


def test_fallback_spaces_follow_gymnasiums_semantics():
    box = fallback_spaces.Box(np.array([0.0, -1.0]), np.array([1.0, np.inf]), (2,), np.float64, seed=3)
    assert box.contains(np.array([0.5, 100.0])) and np.array([0.5, 100.0]) in box
    assert not box.contains(np.array([1.5, 0.0]))  # above high
    assert not box.contains(np.array([0.5, 0.5, 0.5]))  # wrong shape
    assert not box.contains(np.array([0.5, 0.5], dtype=np.complex128))  # cannot be cast
    a = box.sample()
    assert a in box and a.dtype == np.float64
    assert np.array_equal(fallback_spaces.Box(np.array([0.0, -1.0]), np.array([1.0, np.inf]), (2,),
                                              np.float64, seed=3).sample(), a)
    ints = fallback_spaces.Box(0, 255, (4, 4), np.uint8, seed=1)
    assert ints.sample().dtype == np.uint8 and ints.contains(np.full((4, 4), 255, np.uint8))
    assert not ints.contains(np.full((4, 4), 256.0))
    d = fallback_spaces.Dict({"a": box, "b": ints}, seed=9)
    s = d.sample()
    assert s in d and not d.contains({"a": a}) and d["a"] is box
    with pytest.raises(ValueError, match="low must not exceed high"):
        fallback_spaces.Box(1.0, 0.0, (1,))


# --- arguments ---------------------------------------------------------------------------------

def test_arguments_of_the_wrong_type_raise_type_error_naming_them():
    cases = [
        (lambda: avsa.Env(FLUTE_VIOLIN, max_steps="3"), r"^max_steps: expected an int, got str"),
        (lambda: avsa.Env(FLUTE_VIOLIN, step_s="0.1"), r"^step_s: expected a number of seconds or None, got str"),
        (lambda: avsa.Env(FLUTE_VIOLIN, seed=1.5), r"^seed: expected an int from 0 to 2\^53 or None, got float"),
        (lambda: avsa.Env(FLUTE_VIOLIN, size=(320.0, 240)), r"^size: expected \(width, height\) as two ints"),
        (lambda: avsa.Env(FLUTE_VIOLIN, audio="yes"), r"^audio: expected True or False, got str"),
        (lambda: avsa.Env(42), r"^scenario: expected an avsa.Scenario or a path, got int"),
        (lambda: avsa.Env(FLUTE_VIOLIN, reward=3), r"^reward: expected a callable"),
    ]
    for make, message in cases:
        with pytest.raises(TypeError, match=message):
            make()
    env = avsa.Env(FLUTE_VIOLIN, **SIZE)
    with pytest.raises(TypeError, match=r"^seed: expected an int"):
        env.reset(seed="1")
    with pytest.raises(ValueError, match=r"^seed: expected an int from 0 to 2\^53, got -1"):
        env.reset(seed=-1)


def test_actions_and_options_are_checked():
    env = avsa.Env(FLUTE_VIOLIN, max_steps=3, **SIZE)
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
    # A valid action moves the joint towards it; a read-only action array is accepted.
    action = np.array([0.3] + [np.nan] * 6)
    action.setflags(write=False)
    for _ in range(2):
        obs, r, term, trunc, info = env.step(action)
    assert obs["joint_positions"][0] > 0.05
    obs, r, term, trunc, info = env.step(None)  # None: keep every target
    assert trunc and not term  # max_steps = 3
    with pytest.raises(ValueError, match="unknown option"):
        avsa.Env(FLUTE_VIOLIN, colour=True)
    with pytest.raises(avsa.AvsaError, match="step_s"):
        avsa.Env(FLUTE_VIOLIN, step_s=-1)
    with pytest.raises(ValueError, match="options"):
        env.reset(options={"x": 1})


def test_read_only_arrays_are_accepted(rendered):
    image = avsa.read_image(str(rendered["left"]))
    frozen = image.copy()
    frozen.setflags(write=False)
    model = avsa.CellModel()
    a = model.process(image)
    b = model.process(frozen)
    assert np.array_equal(a.corners, b.corners) and len(a.corners) > 0
    assert len(avsa.extract_graph(b, model).vertices) > 0
    assert np.array_equal(frozen, image)  # and nothing wrote into it


def test_custom_reward_is_called_with_obs_and_info():
    seen = []

    def reward(obs, info):
        seen.append((int(obs["audio_samples"]), info["t"]))
        return -2.5

    env = avsa.Env(FLUTE_VIOLIN, reward=reward, **SIZE)
    env.reset()
    _, r, *_ = env.step(np.full(7, np.nan))
    assert r == -2.5 and seen == [(4800, pytest.approx(0.1))]


# --- the loop ----------------------------------------------------------------------------------

def test_paper_policy_reaches_the_focus_sequence_of_avsa_run():
    sc = avsa.Scenario.load(FLUTE_VIOLIN)
    env = avsa.Env(sc, **SIZE)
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
    assert env.focus_sequence == avsa.run(sc, **SIZE).summary["focus_sequence"]
    # The default reward: the robot looks at the last object heard for most of the episode.
    assert total > 0.5 * steps
    # Once ended, an episode takes no more steps.
    with pytest.raises(avsa.AvsaError, match="call reset"):
        env.step(np.full(7, np.nan))


def test_a_policy_that_never_moves_earns_less():
    # Staying at the zero pose: the violin is in view, the flute never is; the paper's policy
    # turns to each sound, so it must earn more of the default reward.
    env = avsa.Env(FLUTE_VIOLIN, **SIZE)

    def returns(policy):
        obs, info = env.reset()
        total = 0.0
        while True:
            obs, r, term, trunc, info = env.step(policy(obs, info))
            total += r
            if term or trunc:
                return total

    still = returns(lambda obs, info: np.array([0, 0, 0, 0, 0, 0, 1.0]))
    paper = returns(avsa.PaperPolicy())
    assert paper > still


def test_two_environments_in_two_threads_match_sequential_runs():
    steps = 40
    sequential = [rollout(avsa.Env(FLUTE_VIOLIN, **SIZE), avsa.PaperPolicy(), steps, seed=s)
                  for s in (1, 2)]
    results = {}

    def worker(seed):
        env = avsa.Env(FLUTE_VIOLIN, **SIZE)  # reset binds it to this thread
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
    env = avsa.Env(FLUTE_VIOLIN, **SIZE)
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


def test_gymnasiums_own_checker_where_it_is_installed():
    # Not a Debian package: this runs where gymnasium is importable (docs/python.md says how).
    gymnasium = pytest.importorskip("gymnasium")
    from gymnasium.utils.env_checker import check_env

    env = avsa.Env(FLUTE_VIOLIN, **SIZE)
    assert isinstance(env, gymnasium.Env)
    check_env(env, skip_render_check=True)
    made = gymnasium.make(avsa.FLUTE_VIOLIN_ID, render_mode="rgb_array")
    check_env(made, skip_render_check=True)
    assert made.spec.max_episode_steps == 300


def _xwd_rgb(path):
    """An X window dump (xwd: ZPixmap, 24 or 32 bits a pixel, LSB first) as (h, w, 3) RGB."""
    import struct

    data = open(path, "rb").read()
    f = struct.unpack(">25I", data[:100])
    header, fmt, width, height, order, bpp, stride, ncolors = (f[0], f[2], f[4], f[5], f[7], f[11],
                                                               f[12], f[19])
    assert fmt == 2 and order == 0 and bpp in (24, 32), f
    off = header + 12 * ncolors
    raw = np.frombuffer(data[off:off + stride * height], dtype=np.uint8).reshape(height, stride)
    step = bpp // 8
    return raw[:, :width * step].reshape(height, width, step)[:, :, [2, 1, 0]]


def _find(screen, picture):
    """Where `picture` lies in `screen`, pixel for pixel, or None."""
    h, w, _ = picture.shape
    probe = h // 2
    needle = np.ascontiguousarray(picture[probe]).tobytes()
    for y in range(probe, screen.shape[0] - (h - probe) + 1):
        row = np.ascontiguousarray(screen[y]).tobytes()
        at = row.find(needle)
        while at >= 0:
            if at % 3 == 0:
                x, top = at // 3, y - probe
                if x + w <= screen.shape[1] and np.array_equal(screen[top:top + h, x:x + w], picture):
                    return top, x
            at = row.find(needle, at + 1)
    return None


def test_render_mode_human_shows_the_live_view_in_a_window(tmp_path, monkeypatch):
    # Under a virtual X display of this test (Xvfb, stopped by its pid): the window shows the
    # live view's picture (env.last_view), pixel for pixel.
    import shutil
    import subprocess
    import time

    if shutil.which("Xvfb") is None or shutil.which("xwd") is None:
        pytest.skip("Xvfb or xwd is not installed (tools/setup.sh installs xvfb and x11-apps)")
    read_fd, write_fd = os.pipe()
    xvfb = subprocess.Popen(["Xvfb", "-displayfd", str(write_fd), "-screen", "0", "1280x1024x24",
                             "-nolisten", "tcp"], pass_fds=(write_fd,), stderr=subprocess.DEVNULL)
    os.close(write_fd)
    try:
        with os.fdopen(read_fd) as r:
            display = ":" + r.readline().strip()
        monkeypatch.setenv("DISPLAY", display)
        env = avsa.Env(FLUTE_VIOLIN, render_mode="human", **SIZE)
        obs, info = env.reset(seed=1)
        assert env.last_view is None  # before the loop's first frame: the cameras are shown
        policy = avsa.PaperPolicy()
        for _ in range(25):
            obs, _, _, _, info = env.step(policy(obs, info))
        picture = env.last_view
        assert picture.shape == (28 + 240 + 150 + 120, 880, 3) and picture.dtype == np.uint8
        assert env.render() is None  # human mode: the window is the rendering
        found = None
        for _ in range(200):  # X draws asynchronously: dump the screen again until it shows
            shot = tmp_path / "screen.xwd"
            subprocess.run(["xwd", "-root", "-silent", "-display", display, "-out", str(shot)],
                           check=True)
            found = _find(_xwd_rgb(shot), picture)
            if found is not None:
                break
            time.sleep(0.02)
        assert found is not None, "the window does not show env.last_view"
        # The left camera's pane is that step's left image under the perception's drawing.
        left = picture[28:28 + 240, :320].astype(int)
        assert np.mean(np.abs(left - obs["left"].astype(int))) < 20
        env.close()
    finally:
        xvfb.terminate()
        xvfb.wait()


def test_render_mode_human_without_a_display_says_so_at_construction(monkeypatch):
    monkeypatch.delenv("DISPLAY", raising=False)
    with pytest.raises(avsa.AvsaError, match="the live view needs an X display"):
        avsa.Env(FLUTE_VIOLIN, render_mode="human", **SIZE)
    monkeypatch.setenv("DISPLAY", ":987")
    with pytest.raises(avsa.AvsaError, match="cannot connect to the X display ':987'"):
        avsa.Env(FLUTE_VIOLIN, render_mode="human", **SIZE)
