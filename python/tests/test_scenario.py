"""Scenario bindings: load with overrides as `avsa run --set`, run the closed loop as `avsa run`,
errors with the CLI's messages."""
from __future__ import annotations

import json

import pytest

import avsa
from conftest import FLUTE_VIOLIN, avsa_cli, read_json


# At 320 x 240 the centre bound is half a pixel of disparity at the plates' 1.83 m, 5.9 cm
# (docs/scenario-format.md: 7 cm at 2 m); the file's 5 cm is for its 640 x 480.
BOUND_320 = "expect.vision_error_cm=6"


def test_run_reaches_the_files_focus_sequence_like_the_cli(scratch):
    sc = avsa.Scenario.load(FLUTE_VIOLIN, [BOUND_320])
    assert sc.name == "flute_violin" and set(sc.objects) == {"violin", "flute"}
    # The expectation comes from the scenario file (its semantics), not from a run.
    expected = sc.expected_focus_sequence
    assert expected == ["violin", "violin", "violin", "flute", "flute", "violin", "flute"]
    result = avsa.run(sc, seed=3, size=(320, 240))
    assert result.out is None
    assert result.summary["focus_sequence"] == expected
    assert result.summary["passed"] is True
    # The same run by the CLI: the same focus sequence, the same attention decisions.
    out = scratch / "cli"
    r = avsa_cli("run", FLUTE_VIOLIN, "--seed", "3", "--size", "320x240", "--no-video",
                 "--set", BOUND_320, "--out", out)
    assert r.status == 0, r.output
    cli = read_json(out / "summary.json")
    assert cli["focus_sequence"] == result.summary["focus_sequence"]
    with open(out / "events.jsonl", encoding="utf-8") as f:
        cli_events = [json.loads(line) for line in f if line.strip()]

    def decisions(events):
        return [(e["t"], e.get("trigger"), e.get("focus")) for e in events if e["type"] == "attention"]

    assert decisions(result.events) == decisions(cli_events)
    assert len(decisions(cli_events)) > 5


def test_run_writes_the_usual_directory(scratch):
    out = scratch / "run"
    result = avsa.run(FLUTE_VIOLIN, out=out, size=(320, 240), until_key="1", video=False)
    assert result.out == str(out)
    for name in ("summary.json", "events.jsonl", "table1.md", "report.html"):
        assert (out / name).is_file(), name
    assert read_json(out / "summary.json")["focus_sequence"] == result.summary["focus_sequence"]
    assert len(result.summary["focus_sequence"]) == 2


def test_overrides_change_fields_and_errors_name_them(scratch):
    sc = avsa.Scenario.load(FLUTE_VIOLIN, {"seed": 7, "sensors.frame_rate_hz": 5})
    assert sc.seed == 7 and sc.frame_rate_hz == 5
    sc2 = sc.with_overrides(["sensors.image=160x120"])
    assert sc2.image_size == (160, 120) and sc2.seed == 7
    # A bad override: the CLI's message (file, --set, field) as an AvsaError.
    r = avsa_cli("run", FLUTE_VIOLIN, "--set", "objects.flute.position_cm=[1,2]", "--out",
                 scratch / "x")
    assert r.status == 1
    with pytest.raises(avsa.AvsaError) as e:
        avsa.Scenario.load(FLUTE_VIOLIN, ["objects.flute.position_cm=[1,2]"])
    assert str(e.value) in r.output and "position_cm" in str(e.value)
    with pytest.raises(avsa.AvsaError, match="PATH=VALUE"):
        avsa.Scenario.load(FLUTE_VIOLIN, ["no equals sign"])
    with pytest.raises(ValueError, match="got a string"):
        avsa.Scenario.load(FLUTE_VIOLIN, "seed=3")


def test_a_malformed_scenario_gives_the_cli_message(scratch):
    bad = scratch / "bad.yaml"
    bad.write_text(FLUTE_VIOLIN.read_text().replace("frame_rate_hz: 10", "frame_rate_hz: fast"))
    # The model path is relative to the scenario's folder: keep it resolvable.
    bad.write_text(bad.read_text().replace("../models/", str(FLUTE_VIOLIN.parent.parent / "models") + "/")
                   .replace("knowledge: flute_violin", f"knowledge: {FLUTE_VIOLIN.parent}/flute_violin"))
    r = avsa_cli("run", bad, "--out", scratch / "y")
    assert r.status == 1
    with pytest.raises(avsa.AvsaError) as e:
        avsa.Scenario.load(bad)
    message = str(e.value)
    assert message in r.output
    assert str(bad) in message and "frame_rate_hz" in message
    with pytest.raises(avsa.AvsaError, match="seed"):
        avsa.run(FLUTE_VIOLIN, seed=-1)


def test_sigint_stops_a_run_cleanly(scratch):
    # SIGINT while avsa.run works: KeyboardInterrupt, no run directory, no staging left.
    import os
    import signal
    import subprocess
    import sys
    import time

    out = scratch / "run"
    script = (
        "import avsa, sys\n"
        "try:\n"
        f"    avsa.run({str(FLUTE_VIOLIN)!r}, out={str(out)!r}, size=(320, 240), video=False)\n"
        "    print('finished')\n"
        "except KeyboardInterrupt:\n"
        "    print('interrupted')\n"
    )
    proc = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, env=os.environ.copy())
    # Wait (without a time bound) until the run's staging directory exists: the loop is running.
    while proc.poll() is None and not any(p.name.startswith("run.partial-") for p in scratch.iterdir()):
        time.sleep(0.01)
    assert proc.poll() is None, proc.communicate()
    proc.send_signal(signal.SIGINT)
    stdout, stderr = proc.communicate()
    assert proc.returncode == 0, stderr
    assert stdout.strip() == "interrupted", stdout + stderr
    assert list(scratch.iterdir()) == []


def test_overlapping_runs_in_threads_give_sigint_back_to_python(scratch):
    # A short run starts first, a longer one while it works: the short one ends first. Each run
    # takes SIGINT for itself while it lives; afterwards Python must get it again (before, the
    # second run restored the first run's handler, and Ctrl-C was lost for good).
    import os
    import signal
    import threading
    import time

    short_out, long_out = scratch / "short", scratch / "long"
    a = threading.Thread(target=avsa.run, args=(FLUTE_VIOLIN,),
                         kwargs={"out": short_out, "size": (320, 240), "until_key": "0", "video": False})
    a.start()
    while a.is_alive() and not any(p.name.startswith("short.partial-") for p in scratch.iterdir()):
        time.sleep(0.005)
    b = threading.Thread(target=avsa.run, args=(FLUTE_VIOLIN,),
                         kwargs={"out": long_out, "size": (320, 240), "until_key": "2", "video": False})
    b.start()
    a.join()
    b.join()
    assert (short_out / "summary.json").is_file() and (long_out / "summary.json").is_file()
    with pytest.raises(KeyboardInterrupt):
        os.kill(os.getpid(), signal.SIGINT)
        for _ in range(1000):  # the handler runs between bytecodes
            time.sleep(0.001)
