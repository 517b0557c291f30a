"""The quickest example runs as a user would run it."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def test_one_kick_example_runs():
    proc = subprocess.run([sys.executable, str(EXAMPLES / "one_kick.py")], capture_output=True, text=True,
                          timeout=300, cwd=EXAMPLES.parent)
    assert proc.returncode == 0, proc.stderr
    assert '"outcome": "kicked"' in proc.stdout


def test_every_example_is_listed():
    listed = (EXAMPLES / "README.md").read_text()
    assert all(f"examples/{p.name}" in listed for p in EXAMPLES.glob("*.py"))
