"""paper/BEYOND.md regenerates byte for byte from the committed reduced results (issue 15):
python/beyond_report.py on paper/results (the paper's channel) and paper/results-beyond."""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

from conftest import REPO, _binary


def test_beyond_report_regenerates_from_the_committed_results(tmp_path: Path):
    out = tmp_path / "BEYOND.md"
    subprocess.run(
        [sys.executable, "python/beyond_report.py", "--paper", "paper/results", "--beyond",
         "paper/results-beyond", "--binary", _binary(), "--out", str(out)],
        cwd=REPO, check=True)
    committed = (REPO / "paper" / "BEYOND.md").read_text()
    made = out.read_text()
    assert made == committed, (
        "paper/BEYOND.md is not what python/beyond_report.py makes from the committed results; "
        "regenerate it (README: Beyond the paper)")
