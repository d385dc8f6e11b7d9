"""Live certified bounds: one updating line on a terminal, log lines otherwise; the CLI
prints them on stderr and keeps stdout to the summary line."""

from __future__ import annotations

import io
import logging
import subprocess
import sys
from pathlib import Path

from sfx.progress import BoundLine, report, reporting

REPO = Path(__file__).resolve().parent.parent


class Tty(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_terminal_line_is_rewritten_in_place():
    out = Tty()
    line = BoundLine("hook[13 B] optimal/bitstar seed=0", stream=out, tty_interval_s=0.0)
    with reporting(line):
        report(0.2, 10)
        report(0.3, 20)  # not an improvement: nothing
        report(0.15, 30)
    line.close()
    text = out.getvalue()
    assert text.count("\r") == 2
    assert "first certified bound 0.2 J" in text
    assert "certified bound 0.15 J after" in text
    assert "30 iterations" in text
    assert text.endswith("\n")


def test_log_lines_off_a_terminal_are_rate_limited_and_end_with_the_last(caplog):
    out = io.StringIO()
    line = BoundLine("run", stream=out, log_interval_s=60.0)
    with caplog.at_level(logging.INFO, logger="sfx.progress"), reporting(line):
        for k in range(50):
            report(1.0 - 0.01 * k, k)
        line.close()
    msgs = [r.getMessage() for r in caplog.records]
    assert len(msgs) == 2  # the first bound, then the last on close
    assert "first certified bound 1 J" in msgs[0]
    assert "0.51 J" in msgs[1]
    assert out.getvalue() == ""


def test_no_reporter_no_output():
    report(0.1, 1)  # nothing installed: a no-op


def test_cli_reports_bounds_on_stderr_and_one_summary_on_stdout(tmp_path):
    p = subprocess.run([sys.executable, "-m", "sfx.run", "estimator=optimal", "planner=bitstar",
                        "budget.iterations=20000", "budget.time_s=60", f"store={tmp_path}/s",
                        f"hydra.run.dir={tmp_path}/run"], cwd=REPO, capture_output=True,
                       text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    assert len([ln for ln in p.stdout.splitlines() if ln.strip()]) == 1
    assert "ellipses[0] optimal/bitstar seed=0: first certified bound" in p.stderr
