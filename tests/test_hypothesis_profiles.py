"""The hypothesis profiles are selectable by option and by environment variable."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
from hypothesis import settings

ROOT = Path(__file__).resolve().parents[1]
PROBE = "RIVERICE_EXPECTED_MAX_EXAMPLES"


def test_probe_active_profile():
    """Run by the tests below in a subprocess; checks the active profile's example count."""
    expected = os.environ.get(PROBE)
    if expected is None:
        pytest.skip("only meaningful inside test_profile_selection")
    assert settings().max_examples == int(expected)


@pytest.mark.parametrize(
    ("args", "env_profile", "expected"),
    [
        (["--hypothesis-profile=thorough"], None, 500),
        ([], "thorough", 500),
        (["--hypothesis-profile=ci"], "thorough", 50),
    ],
)
def test_profile_selection(args, env_profile, expected):
    env = {k: v for k, v in os.environ.items() if k != "HYPOTHESIS_PROFILE"}
    env[PROBE] = str(expected)
    if env_profile:
        env["HYPOTHESIS_PROFILE"] = env_profile
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "pytest",
            "-q",
            "-p",
            "no:cacheprovider",
            f"{Path(__file__).relative_to(ROOT)}::test_probe_active_profile",
            *args,
        ],
        cwd=ROOT,
        env=env,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 0 and "1 passed" in proc.stdout, proc.stdout + proc.stderr


def test_example_database_stays_out_of_git():
    ignored = (ROOT / ".gitignore").read_text().split()
    assert ".hypothesis/" in ignored or ".hypothesis" in ignored
