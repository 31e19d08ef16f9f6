"""Audition bindings: analyse_wav equals `avsa audio --json`; the streaming Audition on NumPy
blocks finds a simulated violin's pitch and direction; argument and file errors."""
from __future__ import annotations

import math
import wave

import numpy as np
import pytest

import avsa
from conftest import SCENE, avsa_cli, read_json

VIOLIN_F0 = 262.0  # the violin preset's fundamental (the scenario's teacher answers by it)


@pytest.fixture(scope="module")
def violin_wav(tmp_path_factory):
    """1.5 s of the simulated violin (sounding 0.2 to 1.2 s) at the flute/violin scene's violin
    position, with its geometry sidecar."""
    d = tmp_path_factory.mktemp("audio")
    wav = d / "violin.wav"
    r = avsa_cli("audio-sim", SCENE, "--source", "violin:violin@70/0.2-1.2", "--seconds", "1.5",
                 "--out", wav)
    assert r.status == 0, r.output
    return wav


def truth_h_alpha_deg():
    """The violin's azimuth in the head frame at the zero pose, positive right: its report-frame
    position (27, -38, 183) cm seen from the camera midpoint (docs/architecture.md), as the
    lateral angle asin(u . e) that an ear pair measures, e the ear axis (x right)."""
    x, y, z = 27.0, -38.0, 183.0
    return math.degrees(math.asin(x / math.sqrt(x * x + y * y + z * z)))


def test_analyse_wav_equals_the_cli(violin_wav, scratch):
    out = scratch / "a.json"
    r = avsa_cli("audio", violin_wav, "--json", out)
    assert r.status == 0, r.output
    assert avsa.analyse_wav(str(violin_wav)) == read_json(out)
    out2 = scratch / "b.json"
    r = avsa_cli("audio", violin_wav, "--json", out2, "--head", "none", "--no-cancellation")
    assert r.status == 0, r.output
    assert avsa.analyse_wav(str(violin_wav), head="none", cancellation=False) == read_json(out2)


def test_streaming_audition_finds_the_violin(violin_wav):
    j = avsa.analyse_wav(str(violin_wav))
    # The same samples through the streaming API, in blocks of a size the CLI does not use.
    samples = wav_samples(violin_wav)
    assert samples.shape[1] == 4 and samples.dtype == np.float32
    audition = avsa.Audition()
    frames, events = [], []
    for s in range(0, len(samples), 777):
        f, e = audition.feed(samples[s:s + 777], False)
        frames += f
        events += e
    events += audition.finish()
    assert audition.samples == len(samples)
    onsets = [e for e in events if e.type == "onset"]
    assert len(onsets) == 1
    (sound,) = audition.sounds
    assert abs(sound.f0_hz - VIOLIN_F0) < 0.01 * VIOLIN_F0
    assert abs(sound.onset_s - 0.2) < 0.1 and abs(sound.offset_s - 1.2) < 0.1
    assert abs(sound.h_alpha_deg - truth_h_alpha_deg()) < 5.0
    # Frames carry pitches with directions; their times advance by the hop (7.5 ms).
    dt = np.diff([f.t for f in frames])
    assert np.allclose(dt, 360 / 48000)
    voiced = [p for f in frames for p in f.pitches if p.direction is not None]
    assert len(voiced) > 50
    assert all(len(p.harmonics) == len(p.harmonic_numbers) for p in voiced)
    # The CLI's result for the same file agrees with the streaming one on what was heard.
    assert len(j["pitches"]) == 1 and abs(j["pitches"][0]["f0_hz"] - sound.f0_hz) < 1.0


def test_the_head_yaw_puts_directions_in_the_world_frame(violin_wav):
    # The head turned 30 degrees left (as if): the same sound, 30 degrees further right of the
    # world's ahead than of the head's.
    samples = wav_samples(violin_wav)
    plain, turned = avsa.Audition(), avsa.Audition()
    events = []
    for s in range(0, len(samples), 480):
        plain.feed(samples[s:s + 480], False)
        _, e = turned.feed(samples[s:s + 480], False, head_yaw_deg=30.0)
        events += e
    events += turned.finish()
    plain.finish()
    (sound,) = turned.sounds
    assert sound.azimuth_world_deg is not None
    assert len(sound.world_direction_track) == len(sound.direction_track)
    assert all(abs(w - (h - 30.0)) < 1e-9 for (_, h), (_, w) in
               zip(sound.direction_track, sound.world_direction_track))
    (onset,) = [e for e in events if e.type == "onset"]
    assert abs(onset.azimuth_world_deg - (onset.h_alpha_deg - 30.0)) < 1e-9
    assert abs(onset.h_alpha_deg - truth_h_alpha_deg()) < 5.0
    assert plain.sounds[0].azimuth_world_deg is None


def wav_samples(path):
    """The WAV's four channels as float32: avsa writes 32-bit float WAVs, which the stdlib wave
    module cannot read, so the RIFF chunks are parsed here."""
    data = path.read_bytes()
    assert data[:4] == b"RIFF" and data[8:12] == b"WAVE"
    pos = 12
    fmt = None
    while pos + 8 <= len(data):
        cid, size = data[pos:pos + 4], int.from_bytes(data[pos + 4:pos + 8], "little")
        body = data[pos + 8:pos + 8 + size]
        if cid == b"fmt ":
            fmt = (int.from_bytes(body[0:2], "little"), int.from_bytes(body[2:4], "little"),
                   int.from_bytes(body[14:16], "little"))
        elif cid == b"data":
            code, channels, bits = fmt
            if bits == 32 and code in (3, 0xFFFE):
                return np.frombuffer(body, "<f4").reshape(-1, channels).astype(np.float32)
            if bits == 16:
                return (np.frombuffer(body, "<i2").reshape(-1, channels) / 32768.0).astype(np.float32)
            raise AssertionError(f"unexpected WAV format {fmt}")
        pos += 8 + size + (size & 1)
    raise AssertionError("no data chunk")


def test_block_and_parameter_errors(violin_wav):
    a = avsa.Audition()
    with pytest.raises(ValueError, match=r"^block: expected an \(n, 4\) float32 array, got float64 array of shape \(10, 4\)"):
        a.feed(np.zeros((10, 4)), False)
    with pytest.raises(ValueError, match=r"^block: .*float32 array of shape \(10, 2\)"):
        a.feed(np.zeros((10, 2), np.float32), False)
    with pytest.raises(ValueError, match=r"^block: .*shape \(40,\)"):
        a.feed(np.zeros(40, np.float32), False)
    with pytest.raises(ValueError, match="unknown parameter 'fft'"):
        avsa.Audition(fft=512)
    with pytest.raises(ValueError, match=r"Audition\(head='cone'\)"):
        avsa.Audition(head="cone")
    with pytest.raises(avsa.AvsaError, match="fft_size"):
        avsa.Audition(fft_size=1000)


def test_file_errors_carry_the_cli_message(scratch):
    missing = scratch / "missing.wav"
    r = avsa_cli("audio", missing)
    assert r.status == 1
    with pytest.raises(avsa.AvsaError) as e:
        avsa.analyse_wav(str(missing))
    assert str(e.value) in r.output
    bad = scratch / "bad.wav"
    with wave.open(str(bad), "wb") as w:  # 8-bit: refused by the reader
        w.setnchannels(4)
        w.setsampwidth(1)
        w.setframerate(48000)
        w.writeframes(bytes(400))
    r = avsa_cli("audio", bad)
    assert r.status == 1
    with pytest.raises(avsa.AvsaError) as e:
        avsa.analyse_wav(str(bad))
    assert str(e.value) in r.output


def test_noise_is_a_sound_without_pitch_from_its_direction(tmp_path):
    """White noise from the violin's place (0.5 to 1.2 s): one sound, broadband, f0 0, its
    direction within 5 degrees (the sphere head) on the streaming API and in `avsa audio`'s JSON."""
    wav = tmp_path / "noise.wav"
    r = avsa_cli("audio-sim", SCENE, "--source", "violin:white@70/0.5-1.2", "--seconds", "1.5",
                 "--out", wav)
    assert r.status == 0, r.output
    audition = avsa.Audition()
    _, events = audition.feed(wav_samples(wav), False)
    events += audition.finish()
    sounds = audition.sounds
    assert len(sounds) == 1
    assert sounds[0].broadband and sounds[0].f0_hz == 0.0
    assert abs(sounds[0].h_alpha_deg - truth_h_alpha_deg()) < 5.0
    assert [e.type for e in events] == ["onset", "offset"]
    assert all(e.broadband for e in events)
    assert abs(events[0].t - 0.5) < 0.05 and abs(events[1].t - 1.2) < 0.1
    j = avsa.analyse_wav(str(wav))
    assert [p["broadband"] for p in j["pitches"]] == [True]
