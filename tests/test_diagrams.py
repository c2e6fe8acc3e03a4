"""The rendered block diagrams in diagrams/ match the code that builds them."""

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_rendered_diagrams_are_current():
    result = subprocess.run([sys.executable, str(ROOT / "scripts" / "render_diagrams.py"), "--check"],
                            capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
