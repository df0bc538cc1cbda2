"""`admitgym describe` and the top-level CLI, end to end in a subprocess."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

from admitgym import profile


def admitgym(*args: str, cwd: Path | None = None) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "admitgym", *args], capture_output=True, text=True, timeout=300, cwd=cwd
    )


def test_help_lists_the_verbs_and_explains_describe():
    top = admitgym("--help")
    assert top.returncode == 0 and "describe" in top.stdout
    sub = admitgym("describe", "--help")
    assert sub.returncode == 0 and "eq. 37" in sub.stdout and "--ke" in sub.stdout


def test_describe_writes_the_plot_and_predicts_a_limit_cycle(tmp_path):
    r = admitgym("describe", "--variant", "cN", "--out", str(tmp_path), "--omegas", "10,60")
    assert r.returncode == 0, r.stderr
    png = tmp_path / "describing_function_cN.png"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "UNSTABLE" in r.stdout and "limit cycle: stable" in r.stdout


def test_describe_reads_a_profile_and_refuses_a_bad_one(tmp_path):
    good = profile.save(profile.paper_profile(), tmp_path / "p.yaml")
    r = admitgym("describe", "--params", str(good), "--out", str(tmp_path), "--omegas", "30")
    assert r.returncode == 0, r.stderr
    bad = tmp_path / "bad.yaml"
    bad.write_text(good.read_text().replace("H: [3000.0]", "H: [10.0]"))
    r = admitgym("describe", "--params", str(bad), "--out", str(tmp_path))
    assert r.returncode == 2
    assert "H >= 1/P" in r.stderr and "Traceback" not in r.stderr
