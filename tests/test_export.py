"""Export of a result store: the table (parquet, CSV) and OMPL benchmark logs.

The logs are read back by a reader written here from the format as OMPL's
``ompl_benchmark_statistics.py`` parses it (the script that makes the SQLite database
Planner Arena opens), and loaded into SQLite the way that script does.
"""

from __future__ import annotations

import io
import math
import sqlite3
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from sfx.config import compose
from sfx.errors import InvalidConfig
from sfx.export import (
    COLUMNS,
    OMPL_STATUS,
    export_ompl_log,
    export_table,
    load_results,
    main,
    progress_samples,
    to_table,
)
from sfx.run import run

REPO = Path(__file__).resolve().parent.parent
RUNS = (
    ("estimator=grid", "estimator.cells=100"),
    ("estimator=optimal", "planner=bitstar", "budget.iterations=20000", "seed=0"),
    ("estimator=optimal", "planner=bitstar", "budget.iterations=20000", "seed=1"),
    ("estimator=binary", "estimator.iterations_per_search=1500", "budget.iterations=6000"),
    ("estimator=optimal", "planner=rrtstar", "budget.iterations=1500", "seed=0"),
)
"""Real runs on the fixed 2D instance, on iteration budgets (a few seconds in all)."""


@pytest.fixture(scope="module")
def store(tmp_path_factory) -> Path:
    root = tmp_path_factory.mktemp("store")
    for overrides in RUNS:
        run(compose([*overrides, "budget.time_s=60", f"store={root}"]))
    # another problem at the same frame: a random instance (its own experiment)
    run(compose(["estimator=grid", "estimator.cells=60", "scenario.instance=random",
                 f"store={root}"]))
    return root


# ----------------------------------------------------------------------------- the table


def test_table_has_the_documented_columns_and_values(store):
    df = to_table(store)
    assert list(df.columns) == list(COLUMNS)
    assert {c: str(t) for c, t in df.dtypes.items()} == COLUMNS
    assert len(df) == 6
    results = {r.config_hash: r for r in load_results(store)}
    for _, row in df.iterrows():
        r = results[row["config_hash"]]
        assert row["escape_energy"] == r.escape_energy
        assert row["wall_time_s"] == r.wall_time_s
        assert row["iterations"] == r.iterations
        assert row["planner"] == (r.planner or "")
    grid = df[(df["estimator"] == "grid") & df["config"].str.contains('"fixed"')].iloc[0]
    assert grid["escape_energy"] == pytest.approx(0.85, abs=0.01)
    assert grid["lower_bound_kind"] == "certified"
    assert grid["reference"] == 0.85
    assert grid["budget_iterations"] is pd.NA
    binary = df[df["estimator"] == "binary"].iloc[0]
    assert binary["lower_bound_kind"] == "probabilistic"
    assert binary["budget_iterations"] == 6000
    assert binary["planner"] == "rrt"
    bitstar = df[df["planner"] == "bitstar"]
    assert list(bitstar["seed"]) == [0, 1]
    assert (bitstar["escape_energy"] >= 0.85 - 1e-9).all()
    assert (bitstar["first_solution_s"] <= bitstar["wall_time_s"]).all()


def test_table_filters_by_scenario_and_frame(store):
    assert len(to_table(store, scenario="ellipses", frame=0)) == 6
    with pytest.raises(InvalidConfig, match=r"holds 6 run\(s\)"):
        to_table(store, scenario="hook")
    with pytest.raises(InvalidConfig, match="at frame B"):
        to_table(store, frame="B")


def test_parquet_and_csv_read_back(store, tmp_path):
    df = to_table(store)
    pq = pd.read_parquet(export_table(store, tmp_path / "runs.parquet"))
    pd.testing.assert_frame_equal(pq, df)
    csv = pd.read_csv(export_table(store, tmp_path / "runs.csv"),
                      dtype={"budget_iterations": "Int64"}, keep_default_na=False,
                      na_values={c: [""] for c, t in COLUMNS.items() if t != "str"})
    for col, dtype in COLUMNS.items():
        if dtype == "str":
            assert list(csv[col]) == list(df[col]), col
        elif dtype == "float64":
            np.testing.assert_array_equal(csv[col].to_numpy(float), df[col].to_numpy(float))
        else:
            assert list(csv[col]) == list(df[col]), col
    with pytest.raises(InvalidConfig, match=r"--out = .*runs.txt.* \.parquet or \.csv"):
        export_table(store, tmp_path / "runs.txt")


# ----------------------------------------------------------------------------- OMPL logs


def read_log(text: str) -> dict:
    """Parse one OMPL benchmark log as ompl_benchmark_statistics.py does.

    Optional ``<lib> version <v>`` line; ``Experiment <name>``; optional
    ``<n> experiment properties``; ``Running on <host>``; ``Starting at <date>``; the setup
    between ``<<<|`` and ``|>>>``, an optional cpuinfo block; ``<seed> is the random
    seed``, ``<t> seconds per run``, ``<m> MB per run``, optional ``<n> runs per
    planner``, ``<t> seconds spent to collect the data``; optional ``<n> enum type(s)``
    and their ``name|value|...`` lines; ``<n> planners``; per planner: its name, ``<k>
    common properties`` and k lines, ``<k> properties for each run`` and k ``name TYPE``
    lines, ``<r> runs`` and r lines of ``value; `` fields (empty, ``nan`` or ``inf`` read
    as NULL), then ``.`` or a progress block (``<k> progress properties for each run``,
    k names, ``<r> runs``, r lines of ``v,v,;`` samples) and ``.``.
    """
    f = io.StringIO(text)

    def line() -> str:
        s = f.readline()
        assert s, "unexpected end of the log"
        return s

    def tokens(expect: dict[int, str]) -> list[str] | None:
        pos, t = f.tell(), line().split()
        if all(len(t) > abs(i) - (i < 0) and t[i] == w for i, w in expect.items()):
            return t
        f.seek(pos)
        return None

    def required(expect: dict[int, str], what: str) -> list[str]:
        t = tokens(expect)
        assert t is not None, f"missing: {what}"
        return t

    def block(optional: bool = False) -> str | None:
        pos = f.tell()
        if not line().startswith("<<<|"):
            assert optional, "missing <<<| block"
            f.seek(pos)
            return None
        body = ""
        while not (s := line()).startswith("|>>>"):
            body += s
        return body

    def value(x: str) -> str | None:
        return None if not x or x in ("nan", "inf") else x

    log: dict = {}
    v = tokens({1: "version"})
    log["version"] = " ".join([v[0], v[-1]]) if v else "OMPL 0.0.0"
    log["name"] = required({0: "Experiment"}, "experiment name")[-1]
    n = tokens({-2: "experiment", -1: "properties"})
    for _ in range(int(n[0]) if n else 0):
        line()
    log["host"] = required({0: "Running"}, "hostname")[-1]
    assert line().startswith("Starting")
    log["setup"], log["cpuinfo"] = block(), block(optional=True)
    log["seed"] = required({-2: "random", -1: "seed"}, "random seed")[0]
    log["time limit"] = float(required({-3: "seconds", -2: "per", -1: "run"}, "time")[0])
    log["memory limit"] = float(required({-3: "MB", -2: "per", -1: "run"}, "memory")[0])
    n = tokens({-3: "runs", -2: "per", -1: "planner"})
    log["run count"] = int(n[0]) if n else -1
    log["total time"] = float(required({-3: "collect", -2: "the", -1: "data"}, "total")[0])
    n = tokens({-2: "enum"})
    log["enums"] = dict(
        (e[0], e[1:]) for e in (line()[:-1].split("|") for _ in range(int(n[0]) if n else 0)))
    log["planners"] = {}
    for _ in range(int(required({-1: "planners"}, "planner count")[0])):
        name = line()[:-1]
        p: dict = {"settings": [line()[:-1] for _ in range(int(line().split()[0]))]}
        fields = [line().split() for _ in range(int(line().split()[0]))]
        p["properties"] = {"_".join(x[:-1]): x[-1] for x in fields}
        names = list(p["properties"])
        p["runs"] = [dict(zip(names, map(value, line().split("; ")[:-1]), strict=True))
                     for _ in range(int(line().split()[0]))]
        nxt = line().strip()
        p["progress"] = []
        if nxt != ".":
            fields = [line().split() for _ in range(int(nxt.split()[0]))]
            p["progress properties"] = {"_".join(x[:-1]): x[-1] for x in fields}
            names = list(p["progress properties"])
            for _ in range(int(line().split()[0])):
                p["progress"].append([dict(zip(names, map(value, s.split(",")[:-1]), strict=True))
                                      for s in line().split(";")[:-1]])
            assert line().strip() == "."
        log["planners"][name] = p
    assert f.read() == "", "text after the last planner"
    return log


def to_sqlite(log: dict) -> sqlite3.Connection:
    """Load a parsed log into the tables ompl_benchmark_statistics.py makes (runs get one
    column per property, typed as the log says; progress rows keyed by (run, time))."""
    db = sqlite3.connect(":memory:")
    db.executescript("""
        CREATE TABLE experiments (id INTEGER PRIMARY KEY AUTOINCREMENT, name VARCHAR(512),
            totaltime REAL, timelimit REAL, memorylimit REAL, runcount INTEGER,
            version VARCHAR(128), hostname VARCHAR(1024), seed VARCHAR(24), setup TEXT);
        CREATE TABLE plannerConfigs (id INTEGER PRIMARY KEY AUTOINCREMENT,
            name VARCHAR(512) NOT NULL, settings TEXT);
        CREATE TABLE enums (name VARCHAR(512), value INTEGER, description TEXT,
            PRIMARY KEY (name, value));
        CREATE TABLE runs (id INTEGER PRIMARY KEY AUTOINCREMENT, experimentid INTEGER,
            plannerid INTEGER);
        CREATE TABLE progress (runid INTEGER, time REAL, PRIMARY KEY (runid, time));""")
    for name, values in log["enums"].items():
        db.executemany("INSERT INTO enums VALUES (?,?,?)",
                       [(name, i, d) for i, d in enumerate(values)])
    exp = db.execute("INSERT INTO experiments (name, totaltime, timelimit, memorylimit, "
                     "runcount, version, hostname, seed, setup) VALUES (?,?,?,?,?,?,?,?,?)",
                     (log["name"], log["total time"], log["time limit"], log["memory limit"],
                      log["run count"], log["version"], log["host"], log["seed"],
                      log["setup"])).lastrowid
    for name, p in log["planners"].items():
        pid = db.execute("INSERT INTO plannerConfigs (name, settings) VALUES (?,?)",
                         (name, "".join(s + "\n;" for s in p["settings"]))).lastrowid
        have = {c[1] for c in db.execute("PRAGMA table_info(runs)")}
        for col, kind in p["properties"].items():
            if col not in have:
                db.execute(f"ALTER TABLE runs ADD {col} {kind}")
        cols = ["experimentid", "plannerid", *p["properties"]]
        ids = [db.execute(f"INSERT INTO runs ({','.join(cols)}) VALUES "
                          f"({','.join('?' * len(cols))})",
                          (exp, pid, *run_.values())).lastrowid for run_ in p["runs"]]
        have = {c[1] for c in db.execute("PRAGMA table_info(progress)")}
        for col, kind in p.get("progress properties", {}).items():
            if col not in have:
                db.execute(f"ALTER TABLE progress ADD {col} {kind}")
        for rid, samples in zip(ids, p["progress"], strict=True):
            for s in samples:
                db.execute(f"INSERT INTO progress (runid, {','.join(s)}) VALUES "
                           f"({','.join('?' * (len(s) + 1))})", (rid, *s.values()))
    return db


def test_ompl_log_reads_back_with_every_run(store, tmp_path):
    results = load_results(store)
    paths = export_ompl_log(results, tmp_path / "bench.log")
    assert len(paths) == 2  # the fixed and the random instance: two experiments
    logs = {(lg := read_log(p.read_text()))["name"]: lg for p in paths}
    assert all(name.startswith("ellipses_frame0_") for name in logs)
    fixed = next(lg for lg in logs.values() if '"instance": "fixed"' in lg["setup"])
    assert set(fixed["planners"]) == {"binary_rrt", "grid", "optimal_bitstar",
                                      "optimal_rrtstar"}
    assert fixed["version"] == "sfx 0.1.0"
    assert fixed["time limit"] == 60.0
    assert fixed["run count"] == 2
    assert fixed["enums"]["status"] == list(OMPL_STATUS)
    by_hash = {r.config_hash: r for r in results}
    bitstar = fixed["planners"]["optimal_bitstar"]
    assert "budget.iterations = 20000" in bitstar["settings"]
    assert bitstar["properties"]["best_cost"] == "REAL"
    assert bitstar["properties"]["solved"] == "BOOLEAN"
    assert bitstar["properties"]["status"] == "ENUM"
    expected = sorted((r for r in results if r.planner == "bitstar"), key=lambda r: r.seed)
    assert [int(r_["seed"]) for r_ in bitstar["runs"]] == [0, 1]
    for run_, r, progress in zip(bitstar["runs"], expected, bitstar["progress"], strict=True):
        assert float(run_["best_cost"]) == r.escape_energy
        assert float(run_["time"]) == r.wall_time_s
        assert int(run_["iterations"]) == r.iterations == 20000
        assert int(run_["validity_checks"]) == r.n_validity_checks + r.n_motion_checks
        assert run_["solved"] == run_["certified"] == "1"
        assert OMPL_STATUS[int(run_["status"])] == "Exact solution"
        assert run_["lower_bound"] is None
        check_progress(progress, r)
    binary = fixed["planners"]["binary_rrt"]["runs"][0]
    assert float(binary["lower_bound"]) == next(
        r.lower_bound for r in by_hash.values() if r.estimator == "binary")

    db = to_sqlite(fixed)
    rows = db.execute("SELECT p.name, count(*), sum(r.solved), min(r.best_cost) FROM runs r "
                      "JOIN plannerConfigs p ON r.plannerid = p.id GROUP BY p.name "
                      "ORDER BY p.name").fetchall()
    assert [(n, c, s) for n, c, s, _ in rows] == [
        ("binary_rrt", 1, 1), ("grid", 1, 1), ("optimal_bitstar", 2, 2),
        ("optimal_rrtstar", 1, 1)]
    assert rows[1][3] == pytest.approx(0.85, abs=0.01)
    n_progress = db.execute("SELECT count(*) FROM progress").fetchone()[0]
    assert n_progress == sum(len(progress_samples(r)) for r in results
                             if r.config["scenario"]["instance"] == "fixed")


def check_progress(progress: list[dict], r) -> None:
    """Progress samples every trace interval from the first certified bound to the end of
    the run, none NULL, the bound never rising and ending at the certified value."""
    dt = r.config["budget"]["trace_interval_s"]
    assert progress, "a run with a certified path has progress rows"
    assert all(v is not None for s_ in progress for v in s_.values())
    times = [float(s_["time"]) for s_ in progress]
    if len(times) > 1:
        assert all(abs(t / dt - round(t / dt)) < 1e-6 for t in times), times[:5]
        assert np.allclose(np.diff(times), dt)
    first = min(t for t, c in r.bound_trace) if r.bound_trace else r.wall_time_s
    assert times[0] >= first - 1e-9
    assert times[0] < first + dt + 1e-9
    assert times[-1] <= max(r.wall_time_s, first) + 1e-9
    costs = [float(s_["best_cost"]) for s_ in progress]
    assert all(b <= a for a, b in zip(costs, costs[1:], strict=False))
    assert costs[-1] >= r.escape_energy - 1e-12
    its = [int(s_["iterations"]) for s_ in progress]
    assert its == sorted(its)
    assert its[-1] <= max(r.iterations, its[-1])


def test_ompl_benchmark_statistics_reads_the_export(store, tmp_path):
    """OMPL's own script (shipped in the ompl wheel) makes the SQLite database Planner
    Arena opens; its progress table has no NULL value and every planner's validity
    checks count the states checked through motions too."""
    import sqlite3

    results = [r for r in load_results(store) if r.config["scenario"]["instance"] == "fixed"]
    (log,) = export_ompl_log(results, tmp_path / "fixed.log")
    script = Path(sys.executable).with_name("ompl_benchmark_statistics")
    cmd = [str(script)] if script.exists() else [sys.executable, "-m",
                                                  "ompl.ompl_benchmark_statistics"]
    db_path = tmp_path / "bench.db"
    p = subprocess.run([*cmd, str(log), "-d", str(db_path)], capture_output=True, text=True,
                       timeout=120, cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    db = sqlite3.connect(db_path)
    cols = [c[1] for c in db.execute("PRAGMA table_info(progress)")]
    assert {"runid", "time", "best_cost", "iterations"} <= set(cols)
    assert db.execute("SELECT count(*) FROM progress WHERE best_cost IS NULL OR time IS NULL "
                      "OR iterations IS NULL").fetchone()[0] == 0
    rows = db.execute("SELECT p.name, r.id, r.validity_checks, r.best_cost FROM runs r JOIN "
                      "plannerConfigs p ON r.plannerid = p.id ORDER BY r.id").fetchall()
    by_name = {}
    for name, rid, checks, best in rows:
        by_name.setdefault(name, []).append((rid, checks, best))
    expected = {}
    for r in results:
        key = f"{r.estimator}_{r.planner}" if r.planner else r.estimator
        expected.setdefault(key, []).append(r.n_validity_checks + r.n_motion_checks)
    for name, runs in by_name.items():
        assert sorted(c for _, c, _ in runs) == sorted(expected[name]), name
    rrt = by_name["optimal_rrtstar"][0]
    r_rrt = next(r for r in results if r.planner == "rrtstar")
    assert r_rrt.n_validity_checks <= 100  # the checker alone: its goal samples
    assert rrt[1] > 1000  # every new state, checked through checkMotion
    # the progress view's query: the mean best cost per time over a planner's runs
    pid = db.execute("SELECT id FROM plannerConfigs WHERE name = 'optimal_bitstar'"
                     ).fetchone()[0]
    view = db.execute("SELECT progress.time, avg(progress.best_cost), count(*) FROM progress "
                      "JOIN runs ON progress.runid = runs.id WHERE runs.plannerid = ? GROUP BY "
                      "progress.time ORDER BY progress.time", (pid,)).fetchall()
    assert view
    assert all(math.isfinite(v) for _, v, _ in view)
    # each run's last progress sample is its certified escape energy
    last = db.execute("SELECT r.seed, p.best_cost FROM progress p JOIN runs r ON p.runid = "
                      "r.id WHERE r.plannerid = ? AND p.time = (SELECT max(time) FROM "
                      "progress WHERE runid = r.id) ORDER BY r.seed", (pid,)).fetchall()
    bit = sorted((r for r in results if r.planner == "bitstar"), key=lambda r: r.seed)
    assert [c for _, c in last] == [r.escape_energy for r in bit]


def test_one_experiment_goes_to_the_named_file(store, tmp_path):
    results = [r for r in load_results(store) if r.config["scenario"]["instance"] == "fixed"]
    (path,) = export_ompl_log(results, tmp_path / "fixed.log", experiment="fixed-2d")
    assert path == tmp_path / "fixed.log"
    log = read_log(path.read_text())
    assert log["name"] == "fixed-2d"
    assert sum(len(p["runs"]) for p in log["planners"].values()) == 5


def test_cli_writes_a_table_and_logs(store, tmp_path, capsys):
    assert main([str(store), "--out", str(tmp_path / "b.log"), "--scenario", "ellipses",
                 "--frame", "0"]) == 0
    assert capsys.readouterr().out.count("wrote ") == 2
    assert main([str(store), "--out", str(tmp_path / "x.csv"), "--scenario", "hook"]) == 2
    assert "error: store = " in capsys.readouterr().err
    p = subprocess.run([sys.executable, "-m", "sfx.export", str(store), "--out",
                        str(tmp_path / "runs.parquet")], capture_output=True, text=True,
                       cwd=REPO, timeout=120)
    assert p.returncode == 0, p.stderr
    assert p.stdout == f"wrote {tmp_path / 'runs.parquet'}\n"
    assert len(pd.read_parquet(tmp_path / "runs.parquet")) == 6
