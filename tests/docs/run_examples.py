#!/usr/bin/python3
"""Runs the examples of the docs as written (Docs.ExamplesRunAsWritten).

Every ```sh and ```python block of docs/sweeps.md and docs/python.md, and of README.md the
Python example and the sweep example (the quick start is CI itself), runs in a fresh directory
that holds the repository's scenarios, models, examples and bench (as links) and the build's
tools and Python package at build/release/, with avsa on the PATH. ```text blocks are synopses
and output; ```yaml blocks are files: the worked sweep example must be examples/flute_depth.sweep.yaml
as it is (README.md's copy without its comments).

A shell command may exit 0 or 2 (a run that ran to its end and an expectation failed: a result,
docs/sweeps.md); anything else fails the test. A Python block must exit 0; one that imports
gymnasium runs only where gymnasium is installed.

    run_examples.py ROOT BUILD_DIR
"""
from __future__ import annotations

import os
import re
import subprocess
import sys
import tempfile
from pathlib import Path


def blocks(md: Path):
    """(info string, text, first line) of each fenced block."""
    lines = md.read_text(encoding="utf-8").split("\n")
    i = 0
    while i < len(lines):
        m = re.match(r"^```(\w*)\s*$", lines[i])
        if not m:
            i += 1
            continue
        j = i + 1
        while j < len(lines) and not lines[j].startswith("```"):
            j += 1
        yield m.group(1), "\n".join(lines[i + 1:j]) + "\n", i + 2
        i = j + 1


def without_comments(text: str) -> str:
    return "\n".join(l for l in text.split("\n") if l.strip() and not l.lstrip().startswith("#"))


def main() -> int:
    root, build = Path(sys.argv[1]).resolve(), Path(sys.argv[2]).resolve()
    avsa = build / "tools" / "avsa"
    example = (root / "examples" / "flute_depth.sweep.yaml").read_text(encoding="utf-8")
    failures = []
    keep = os.environ.get("AVSA_KEEP_TEST_OUTPUT") is not None
    with tempfile.TemporaryDirectory(prefix="avsa_docs_") as tmp:
        work = Path(tempfile.mkdtemp(prefix="avsa_docs_kept_")) if keep else Path(tmp)
        if keep:
            print(f"the examples' directory: {work}")
        for name in ("scenarios", "models", "examples", "bench"):
            (work / name).symlink_to(root / name)
        (work / "build").mkdir()
        (work / "build" / "release").symlink_to(build)
        env = dict(os.environ)
        env["PATH"] = f"{avsa.parent}:{env.get('PATH', '')}"
        env["PYTHONPATH"] = str(build / "python")
        env["PYTHONDONTWRITEBYTECODE"] = "1"
        env.pop("DISPLAY", None)
        try:
            import importlib.util
            have_gymnasium = importlib.util.find_spec("gymnasium") is not None
        except (ImportError, ValueError):
            have_gymnasium = False
        ran = 0
        for doc in ("docs/sweeps.md", "docs/python.md", "README.md"):
            for lang, text, line in blocks(root / doc):
                where = f"{doc}:{line}"
                if lang == "yaml" and "name: flute depth and every frame" in text:
                    if without_comments(text) != without_comments(example):
                        failures.append(f"{where}: the sweep example differs from "
                                        "examples/flute_depth.sweep.yaml")
                    continue
                if doc == "README.md" and not (lang == "python" or "avsa sweep" in text):
                    continue
                if lang == "sh":
                    # Each command's status: 0, or 2 (an expectation failed); stop at another.
                    script = ("trap 'rc=$?; if [ $rc -ne 2 ]; then echo \"exit $rc: $BASH_COMMAND\"; "
                              "exit $rc; fi' ERR\n" + text)
                    cmd = ["bash", "-c", script]
                elif lang == "python":
                    if "import gymnasium" in text and not have_gymnasium:
                        print(f"{where}: skipped (gymnasium is not installed)")
                        continue
                    cmd = ["/usr/bin/python3", "-c", text]
                else:
                    continue
                print(f"{where}: {lang} block", flush=True)
                proc = subprocess.run(cmd, cwd=work, env=env, capture_output=True, text=True,
                                      check=False)
                ran += 1
                if proc.returncode != 0:
                    failures.append(f"{where}: exit {proc.returncode}\n{text}\n--- output:\n"
                                    f"{proc.stdout[-3000:]}{proc.stderr[-3000:]}")
        # What the blocks say they write is there.
        for path in ("out/flute_depth/report.html", "out/flute_depth/results.csv", "sweep.png",
                     "out/near/summary.json", "out/scene.wav"):
            if not (work / path).exists():
                failures.append(f"{path}: an example says it writes it, and it is missing")
    for f in failures:
        print("FAILED " + f)
    print(f"{ran} blocks run, {len(failures)} failures")
    return 1 if failures or ran < 10 else 0


if __name__ == "__main__":
    sys.exit(main())
