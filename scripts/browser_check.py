"""Check in a real browser that JupyterLab opens the notebooks as a researcher expects.

    python scripts/browser_check.py [--screenshot docs/jupyterlab-gamma.png]

Starts JupyterLab (this environment's, rooted at the repository, on a free port of
127.0.0.1) and drives headless Chromium (Debian's ``/usr/bin/chromium``, through the
``playwright`` package; no browser download): double-clicks ``notebooks/gamma.py`` in
the file browser, checks that a notebook opened (jupytext's "Jupytext Notebook" viewer,
the default that sfx installs as ``share/jupyter/lab/settings/overrides.d/sfx.json``)
and not a text editor, runs the notebook's first cells and checks that the result store
and the reports resolve to the repository root's ``results/`` and ``reports/`` although
the kernel starts in ``notebooks/``. Saves a screenshot; exits 0 when every check passed.
Nothing is saved into the notebook (autosave is off for the check; the file is compared
before and after).

Needs ``pip install -e ".[browser]"`` and ``apt-get install chromium``.
"""

from __future__ import annotations

import argparse
import json
import os
import secrets
import socket
import subprocess
import sys
import tempfile
import time
import urllib.request
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
CHROMIUM_FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
                  "--no-first-run", "--disable-background-networking",
                  "--disable-component-update", "--disable-sync"]
"""The flags this machine's Chromium needs (no network but loopback)."""


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def start_lab(port: int, token: str, home: Path) -> subprocess.Popen:
    """JupyterLab at the repository root as ``sfx lab`` starts it (the default-viewer
    setting put in place first); a private user-settings folder (autosave off, so the
    check never writes the notebook) and runtime folder."""
    from sfx.lab import install_settings

    install_settings()
    settings = home / "lab-user-settings" / "@jupyterlab" / "docmanager-extension"
    settings.mkdir(parents=True)
    (settings / "plugin.jupyterlab-settings").write_text(json.dumps({"autosave": False}))
    news = home / "lab-user-settings" / "@jupyterlab" / "apputils-extension"
    news.mkdir(parents=True)
    (news / "notification.jupyterlab-settings").write_text(json.dumps({"fetchNews": "false"}))
    env = {**os.environ, "JUPYTERLAB_SETTINGS_DIR": str(home / "lab-user-settings"),
           "JUPYTERLAB_WORKSPACES_DIR": str(home / "workspaces"),
           "JUPYTER_RUNTIME_DIR": str(home / "runtime")}
    cmd = [sys.executable, "-m", "jupyter", "lab", "--no-browser", f"--port={port}",
           "--ServerApp.ip=127.0.0.1", f"--IdentityProvider.token={token}",
           f"--ServerApp.root_dir={REPO}", "--ServerApp.port_retries=0",
           *(["--allow-root"] if hasattr(os, "geteuid") and os.geteuid() == 0 else [])]
    log = (home / "lab.log").open("w")
    proc = subprocess.Popen(cmd, env=env, stdout=log, stderr=subprocess.STDOUT, cwd=REPO)
    log.close()  # the child holds its own descriptor
    deadline = time.time() + 90
    while time.time() < deadline:
        try:
            urllib.request.urlopen(f"http://127.0.0.1:{port}/api/status?token={token}",
                                   timeout=2)
            return proc
        except OSError as err:
            if proc.poll() is not None:
                raise RuntimeError(f"jupyter lab exited: {(home / 'lab.log').read_text()}"
                                   ) from err
            time.sleep(0.5)
    proc.terminate()
    raise RuntimeError("jupyter lab did not answer within 90 s")


def check(screenshot: Path, chromium: str) -> list[str]:
    """Run the check; the failures (empty: it passed)."""
    from playwright.sync_api import sync_playwright

    notebook = REPO / "notebooks" / "gamma.py"
    before = notebook.read_bytes()
    stray = [REPO / "notebooks" / "results", REPO / "notebooks" / "reports"]
    had_stray = [p.exists() for p in stray]
    failures: list[str] = []
    port, token = free_port(), secrets.token_hex(16)
    with tempfile.TemporaryDirectory(prefix="sfx-lab-") as tmp:
        lab = start_lab(port, token, Path(tmp))
        try:
            with sync_playwright() as pw:
                browser = pw.chromium.launch(executable_path=chromium, headless=True,
                                             args=CHROMIUM_FLAGS)
                page = browser.new_page(viewport={"width": 1400, "height": 900})
                page.goto(f"http://127.0.0.1:{port}/lab/tree/notebooks?token={token}")
                item = page.locator(".jp-DirListing-item", has_text="gamma.py").first
                item.wait_for(timeout=60_000)
                item.dblclick()
                panel = page.locator(".jp-NotebookPanel:visible")
                try:
                    panel.wait_for(timeout=30_000)
                except Exception:  # noqa: BLE001 - reported as a failure below
                    failures.append("double-clicking gamma.py opened no notebook")
                if page.locator(".jp-FileEditor:visible").count():
                    failures.append("gamma.py opened in a text editor")
                if not failures:
                    # wait for the kernel, then run the title, parameters and setup cells
                    page.get_by_text("Python 3 (ipykernel) | Idle").first.wait_for(
                        timeout=120_000)
                    time.sleep(1.0)
                    cells = panel.locator(".jp-Cell")
                    cells.nth(1).locator(".jp-InputArea-editor").click()  # the parameters
                    for _ in range(2):  # the parameters cell and the setup cell
                        page.keyboard.press("Shift+Enter")
                        time.sleep(0.5)
                    out = panel.locator(".jp-OutputArea-output", has_text="result store:")
                    try:
                        out.first.wait_for(timeout=120_000)
                        text = out.first.inner_text()
                        out.first.scroll_into_view_if_needed()
                    except Exception:  # noqa: BLE001
                        text = ""
                        err = panel.locator(".jp-OutputArea-output[data-mime-type="
                                            "'application/vnd.jupyter.stderr']")
                        shown = err.first.inner_text()[:300] if err.count() else ""
                        failures.append("the setup cell printed no 'result store:' line"
                                        + (f": {shown}" if shown else ""))
                    if text and "result store: ../results" not in text:
                        failures.append(f"the store does not resolve to the root's results/: "
                                        f"{text!r}")
                    if text and "reports: ../reports/gamma" not in text:
                        failures.append(f"reports do not resolve to the root's reports/: "
                                        f"{text!r}")
                    time.sleep(1.0)
                screenshot.parent.mkdir(parents=True, exist_ok=True)
                page.screenshot(path=str(screenshot))
                browser.close()
        finally:
            lab.terminate()
            try:
                lab.wait(timeout=30)
            except subprocess.TimeoutExpired:
                lab.kill()
    if notebook.read_bytes() != before:
        notebook.write_bytes(before)
        failures.append("notebooks/gamma.py was modified (restored)")
    for p, had in zip(stray, had_stray, strict=True):
        if p.exists() and not had:
            failures.append(f"{p.relative_to(REPO)} was created (paths resolved against the "
                            "kernel's folder)")
    return failures


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--screenshot", type=Path, default=REPO / "docs" / "jupyterlab-gamma.png")
    ap.add_argument("--chromium", default="/usr/bin/chromium")
    a = ap.parse_args(argv)
    failures = check(a.screenshot, a.chromium)
    for f in failures:
        sys.stderr.write(f"FAILED: {f}\n")
    if not failures:
        sys.stdout.write(f"browser check passed; screenshot: {a.screenshot}\n")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
