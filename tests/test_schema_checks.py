"""Schema-derived checks (sfx.validate): every numeric field of every scenario and
estimator schema is refused at load, naming the field, when it holds NaN, an infinity, a
magnitude no fixture has, or a value outside its range; a field added to a schema is
covered without a line here (the walk reads the schemas)."""

from __future__ import annotations

import copy
import math
import subprocess
import sys
from dataclasses import replace
from functools import cache
from pathlib import Path

import pytest

from sfx.config import ESTIMATOR_CONFIGS, SCENARIOS, compose
from sfx.errors import InvalidConfig
from sfx.run import run
from sfx.validate import MAGNITUDE_LIMIT, SEED_MAX, check_config, field_range, numeric_fields

REPO = Path(__file__).resolve().parent.parent


def _is_int_field(f) -> bool:
    return "int" in str(f.type) and "float" not in str(f.type)


def _poison(value, bad):
    """``value`` with its first number replaced by ``bad`` (a list keeps its shape)."""
    if isinstance(value, list):
        out = copy.deepcopy(value)
        node = out
        while node and isinstance(node[0], list):
            node = node[0]
        if not node:
            return [bad]
        node[0] = bad
        return out
    return bad


def _bad_values(f, value):
    low, high, _ = field_range(f)
    if _is_int_field(f):
        out = [10**13]
        if low is not None:
            out.append(int(low) - 1)
        if high is not None:
            out.append(int(high) + 1)
        return out
    out = [math.nan, math.inf, -math.inf, 1e308]
    if low is not None and not isinstance(value, list):
        out.append(low - 1.0)
    return out


def _cases(group: str, schemas: dict[str, type]):
    for name, schema in schemas.items():
        for f in numeric_fields(schema):
            yield pytest.param(group, name, f.name, id=f"{group}={name}.{f.name}")


@cache
def _base(group: str, name: str):
    return compose([f"{group}={name}", "budget.time_s=0.5"])


def _with(cfg, group: str, field_name: str, value):
    return replace(cfg, **{group: replace(getattr(cfg, group), **{field_name: value})})


@pytest.mark.parametrize(("group", "name", "field_name"),
                         [*_cases("scenario", SCENARIOS), *_cases("estimator", ESTIMATOR_CONFIGS)])
def test_every_numeric_field_refuses_nan_inf_huge_and_out_of_range(group, name, field_name,
                                                                   tmp_path):
    base = replace(_base(group, name), store=str(tmp_path / "store"),
                   frames_dir=str(tmp_path / "frames"))
    check_config(base)  # the defaults pass
    f = next(f for f in numeric_fields(type(getattr(base, group))) if f.name == field_name)
    value = getattr(getattr(base, group), field_name)
    for bad in _bad_values(f, value):
        poisoned = _poison(value, bad) if value is not None else bad
        with pytest.raises(InvalidConfig) as err:
            run(_with(base, group, field_name, poisoned))
        assert err.value.field == f"{group}.{field_name}", (bad, str(err.value))
        assert "is invalid:" in str(err.value)
    assert not (tmp_path / "store").exists()
    assert not (tmp_path / "frames").exists()


def test_the_walk_covers_every_numeric_field_of_every_schema():
    # no numeric field escapes the walk: each scalar or list of numbers is found
    for schema in [*SCENARIOS.values(), *ESTIMATOR_CONFIGS.values()]:
        found = {f.name for f in numeric_fields(schema)}
        for name, value in vars(schema()).items():
            flat = value
            while isinstance(flat, list) and flat:
                flat = flat[0]
            if isinstance(flat, int | float) and not isinstance(flat, bool):
                assert name in found, (schema.__name__, name)


def test_messages_carry_the_fields_unit():
    cfg = compose(["scenario=hook"])
    with pytest.raises(InvalidConfig, match=r"scenario.friction = nan .*Coulomb coefficient"):
        check_config(_with(cfg, "scenario", "friction", math.nan))
    with pytest.raises(InvalidConfig, match=r"scenario.drop_height = nan .* m\b"):
        check_config(_with(cfg, "scenario", "drop_height", math.nan))
    with pytest.raises(InvalidConfig, match=r"scenario.mass = 1e\+308 .*<= 1e\+12.*kg"):
        check_config(_with(cfg, "scenario", "mass", 1e308))
    cfg = compose(["estimator=optimal"])
    with pytest.raises(InvalidConfig, match=r"estimator.gamma = 1e\+308 .*hybrid cost"):
        check_config(_with(cfg, "estimator", "gamma", 1e308))


@pytest.mark.parametrize("seed", [-1, SEED_MAX + 1, 2**64])
def test_seed_out_of_range_is_refused(seed):
    with pytest.raises(InvalidConfig, match=rf"seed = {seed} is invalid: an integer in \[0, "):
        check_config(replace(compose([]), seed=seed))
    with pytest.raises(InvalidConfig, match="scenario.instance_seed"):
        check_config(_with(compose([]), "scenario", "instance_seed", seed))


def test_limits_are_what_the_docs_say():
    assert MAGNITUDE_LIMIT == 1e12
    assert SEED_MAX == 2**31 - 2
    check_config(replace(compose([]), seed=SEED_MAX))


def cli(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "sfx.run", *args], cwd=cwd,
                          capture_output=True, text=True, timeout=120)


@pytest.mark.parametrize(("args", "message"), [
    (("scenario=hook", "scenario.friction=nan"), "error: scenario.friction = nan is invalid"),
    (("scenario=hook", "scenario.drop_height=nan"),
     "error: scenario.drop_height = nan is invalid"),
    (("scenario.mass=1e308",), "error: scenario.mass = 1e+308 is invalid"),
    (("estimator.gamma=1e308",), "error: estimator.gamma = 1e+308 is invalid"),
    (("seed=-1",), "error: seed = -1 is invalid"),
    (("seed=99999999999999999999",), "error: seed = 99999999999999999999 is invalid"),
])
def test_cli_refuses_with_exit_2_and_no_traceback(args, message, tmp_path):
    p = cli(*args, f"store={tmp_path}/s", f"hydra.run.dir={tmp_path}/run", cwd=tmp_path)
    assert p.returncode == 2, p.stderr
    assert message in p.stderr
    assert "Traceback" not in p.stderr
    assert not (tmp_path / "s").exists()


# ----------------------------------------------------------------------------- overflow


def test_overflowing_energy_is_refused_by_the_problem_itself():
    # the API path, without the config walk: E = m g y overflows at the start
    from sfx.scenarios.ellipses import make_problem

    with pytest.raises(InvalidConfig, match=r"energy = \[.*inf.*finite energies \(J\)"):
        make_problem(mass=1e300, g=1e10)
    assert math.isfinite(make_problem(mass=1e6, g=1e6).e_start)


def test_estimator_api_checks_the_schema_too():
    from sfx.estimators import estimate
    from sfx.scenarios.ellipses import make_problem

    with pytest.raises(InvalidConfig, match=r"estimator.gamma = 1e\+308 is invalid"):
        estimate("optimal", make_problem(), gamma=1e308)
    with pytest.raises(InvalidConfig, match=r"estimator.cells = -3 is invalid"):
        estimate("grid", make_problem(), cells=-3)
