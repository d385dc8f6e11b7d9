"""Checks derived from the schemas: every numeric field of a config, validated at load.

A scenario or estimator schema (a dataclass, see :mod:`sfx.scenarios.base` and
:mod:`sfx.estimators.base`) declares its fields with defaults and units in its
docstring; :func:`check_config` walks every field of a composed :class:`sfx.config.Config`
(scenario, estimator, planner, budget, seed) and refuses, with
:class:`~sfx.errors.InvalidConfig` naming the field, the value, the valid range and the
field's meaning and unit (read off the schema's docstring):

* a NaN or an infinity anywhere (scalars and every entry of a list, nested lists too);
* a magnitude above :data:`MAGNITUDE_LIMIT` (every quantity of sfx is in SI units of a
  tabletop fixture; a product of a few numbers below the limit cannot overflow float64,
  which ``mass = 1e308`` does in m g);
* a value outside the field's range: declared with :func:`ranged` (metadata
  ``range = (low, high, low_open)``), else derived from the default's sign: a field whose
  default is >= 0 must be >= 0 (sizes, masses, times, coefficients), a field whose
  default is negative or null has no sign constraint here (its module checks it);
* a seed (a field named ``seed`` or ``*_seed``) outside ``[0, SEED_MAX]``; a
  motion-checking step (``resolution``, m) below :data:`MIN_RESOLUTION`.

A new field is covered the moment it is declared. What a schema cannot express (a
radius below another, a goal clear of the obstacles) stays in the scenario's own check.
"""

from __future__ import annotations

import ast
import inspect
import math
import re
import textwrap
from dataclasses import MISSING, Field, field, fields, is_dataclass
from functools import cache
from typing import Any

from sfx.errors import InvalidConfig

__all__ = ["MAGNITUDE_LIMIT", "MIN_RESOLUTION", "SEED_MAX", "check_config", "check_schema", "field_doc",
           "field_range", "numeric_fields", "ranged"]

MAGNITUDE_LIMIT = 1e12
"""Largest magnitude of any number of a config (in the field's SI unit)."""

SEED_MAX = 2**31 - 2
"""Largest seed: OMPL's RNG takes ``seed % (2**31 - 1) + 1``, so seeds above this would
collide with smaller ones; numpy takes any non-negative integer and the export stores
seeds as int64."""


def ranged(default: Any = MISSING, *, low: float | None = None, high: float | None = None,
           low_open: bool = False, default_factory: Any = MISSING,
           metadata: dict | None = None) -> Any:
    """A schema field with a declared range ``[low, high]`` (``(low, high]`` if
    ``low_open``); ``None`` leaves that side open. Overrides the sign rule of
    :func:`field_range`."""
    md = dict(metadata or {}, range=(low, high, low_open))
    if default_factory is not MISSING:
        return field(default_factory=default_factory, metadata=md)
    return field(default=default, metadata=md)


def _default(f: Field) -> Any:
    if f.default is not MISSING:
        return f.default
    if f.default_factory is not MISSING:
        return f.default_factory()
    return None


def _is_number(v: Any) -> bool:
    return isinstance(v, int | float) and not isinstance(v, bool)


def is_seed(name: str) -> bool:
    """A field holding a random seed (``seed``, ``instance_seed``, ...)."""
    return name == "seed" or name.endswith("_seed")


MIN_RESOLUTION = 1e-6
"""Smallest motion-checking step (m): the certificate re-checks a path at 8 states per
step, so a finer step costs more than 1e7 checks per metre of path (1e-12 never ends)."""


def field_range(f: Field) -> tuple[float | None, float | None, bool]:
    """``(low, high, low_open)`` of a numeric field: declared (:func:`ranged`), a seed's,
    a motion-checking step's (a field named ``resolution``: >= :data:`MIN_RESOLUTION`),
    or from the sign of its default (>= 0 if the default is >= 0, else unbounded)."""
    if "range" in f.metadata:
        return tuple(f.metadata["range"])  # type: ignore[return-value]
    if is_seed(f.name):
        return 0, SEED_MAX, False
    if f.name == "resolution":
        return MIN_RESOLUTION, None, False
    d = _default(f)
    if _is_number(d) and d >= 0:
        return 0, None, False
    return None, None, False


def numeric_fields(schema: type) -> list[Field]:
    """The fields of ``schema`` that hold numbers (scalars, optional scalars or lists of
    numbers, judged by the default and the annotation)."""
    out = []
    for f in fields(schema):
        d = _default(f)
        ann = str(f.type)
        if isinstance(d, bool) or "bool" in ann and "float" not in ann and "int" not in ann:
            continue
        if _is_number(d) or ("float" in ann or "int" in ann) and "str" not in ann:
            out.append(f)
    return out


def _fmt(v: float) -> str:
    return str(v) if isinstance(v, int) else f"{v:g}"


def _describe_range(low: float | None, high: float | None, low_open: bool) -> str:
    parts = []
    if low is not None:
        parts.append(f"{'>' if low_open else '>='} {_fmt(low)}")
    if high is not None or low is not None:
        parts.append(f"<= {_fmt(high if high is not None else MAGNITUDE_LIMIT)}")
        return " and ".join(parts)
    return f"of magnitude <= {MAGNITUDE_LIMIT:g}"


def _bad(v: Any, low: float | None, high: float | None, low_open: bool) -> bool:
    if not _is_number(v) or not math.isfinite(v) or abs(v) > MAGNITUDE_LIMIT:
        return True
    if low is not None and (v <= low if low_open else v < low):
        return True
    return high is not None and v > high


def _walk(v: Any) -> list[Any]:
    """The numbers of a scalar or (nested) list, and anything that is not a number."""
    if isinstance(v, list | tuple):
        return [x for item in v for x in _walk(item)]
    return [v]


def check_schema(obj: Any, prefix: str) -> None:
    """Refuse a NaN, an infinity, an absurd magnitude or an out-of-range value in any
    numeric field of the dataclass ``obj`` (fields named ``<prefix>.<field>``)."""
    if obj is None or not is_dataclass(obj):
        return
    for f in numeric_fields(type(obj)):
        v = getattr(obj, f.name, None)
        if v is None:
            continue
        low, high, low_open = field_range(f)
        listed = isinstance(v, list | tuple)
        integer = "int" in str(f.type) and "float" not in str(f.type)
        for x in _walk(v):
            if isinstance(x, str | bool) or x is None:
                continue  # a list of names, or a type the schema refuses itself
            if _bad(x, low, high, low_open if not listed else False):
                rng = _describe_range(low, high, low_open)
                valid = (f"finite numbers only, each {rng}" if listed else
                         f"{'an integer' if integer else 'a finite number'} {rng}")
                doc = field_doc(type(obj), f.name)
                raise InvalidConfig(f"{prefix}.{f.name}", v,
                                    valid + (f"; {f.name}: {doc}" if doc else ""))


def check_config(cfg: Any) -> None:
    """Check every numeric field of a composed run config at load (see the module
    docstring): scenario, estimator, planner, budget and profile fields, and the seed."""
    seed = getattr(cfg, "seed", 0)
    if not (isinstance(seed, int) and not isinstance(seed, bool) and 0 <= seed <= SEED_MAX):
        raise InvalidConfig("seed", seed, f"an integer in [0, {SEED_MAX}] (OMPL's RNG takes "
                            "seed % (2**31 - 1) + 1: larger seeds repeat smaller ones)")
    for group in ("scenario", "estimator", "planner", "budget", "profile"):
        check_schema(getattr(cfg, group, None), group)


# ----------------------------------------------------------------------------- field docs


_NAME = r"[A-Za-z_][A-Za-z0-9_]*(?: \([^)]*\))?"
_ENTRY = re.compile(rf"((?:{_NAME}, )*{_NAME}) : ")


@cache
def _docs(schema: type) -> dict[str, str]:
    """Field name -> its description: the attribute docstring under the field, else the
    ``Attributes`` entry of the class docstring (of the class or a base class)."""
    out: dict[str, str] = {}
    for cls in reversed(schema.__mro__):
        if cls is object or not is_dataclass(cls):
            continue
        doc = inspect.getdoc(cls) or ""
        if "Attributes" in doc:
            text = doc.split("Attributes", 1)[1].split("\n", 2)[-1]
            text = " ".join(text.split())
            hits = list(_ENTRY.finditer(text))
            for i, m in enumerate(hits):
                end = hits[i + 1].start() if i + 1 < len(hits) else len(text)
                desc = text[m.end():end].strip().rstrip(";.").strip()
                for name in re.sub(r" \([^)]*\)", "", m.group(1)).split(", "):
                    out[name] = desc
        try:
            tree = ast.parse(textwrap.dedent(inspect.getsource(cls)))
        except (OSError, TypeError, SyntaxError):
            continue
        body = tree.body[0].body if tree.body and isinstance(tree.body[0], ast.ClassDef) else []
        for a, b in zip(body, body[1:], strict=False):
            if (isinstance(a, ast.AnnAssign) and isinstance(a.target, ast.Name)
                    and isinstance(b, ast.Expr) and isinstance(b.value, ast.Constant)
                    and isinstance(b.value.value, str)):
                out[a.target.id] = " ".join(b.value.value.split())
    return out


def field_doc(schema: type, name: str) -> str:
    """What the field ``name`` of ``schema`` is, with its unit (from the docstrings; else
    the schema's one-line summary, which states the units of the rest)."""
    doc = _docs(schema).get(name)
    if doc:
        return doc
    summary = " ".join((inspect.getdoc(schema) or "").split("\n\n", 1)[0].split())
    return f"see {schema.__name__}: {summary}" if summary else ""
