"""Floating point that does not depend on the CPU model.

numpy and OpenBLAS choose their kernels when they load, from the instruction sets the CPU
has. An Intel Xeon with AVX-512 then runs other code than an AMD EPYC without it:
numpy's AVX-512 float64 ``exp``, ``log``, ``arctan2``, ``power`` and the trigonometric
inverses (SVML-derived) round differently in the last bit from the AVX2 and scalar
paths, and OpenBLAS has a GEMM kernel per core type. A difference in the last bit of a
scene's geometry is enough to change which edge a 1 000 000-sample roadmap keeps
(measured: band n5 0.0757 J on a Xeon, 0.0862 J on an EPYC, same commit and budget;
these kernels are the likely cause, not confirmed on the Xeon).

:func:`pin` (called by ``import sfx``, before sfx imports numpy) sets, unless they are
already set:

- ``NPY_DISABLE_CPU_FEATURES`` to numpy's AVX-512 groups, so numpy runs its AVX2 (x86-64-v3)
  code on any machine that has AVX2. The names are numpy 2.4's; other numpy versions are
  left alone, since a name numpy does not dispatch is an ``ImportWarning``;
- ``OPENBLAS_CORETYPE`` to ``Haswell`` (AVX2 and FMA) on x86-64 CPUs that have AVX2.

numba needs nothing: without ``fastmath`` its code keeps IEEE semantics on any instruction
set (no contraction into FMA, no reassociation), and its ``math`` functions are glibc's.
Measured on an EPYC (band n3, 1 000 000 samples): the host build, ``NUMBA_CPU_NAME=generic``
and the pinned numpy and OpenBLAS give the same escape energy to the last bit and the
same number of validity checks.

The variables act only on libraries loaded after them: in a process that imported numpy
before sfx, :func:`describe` says what numpy runs (``numpy_dispatch``) and :func:`pin`
warns if that is AVX-512 code. Child processes (papermill's kernels, joblib's workers)
inherit them.
"""

from __future__ import annotations

import os
import platform
import sys
from importlib import metadata
from pathlib import Path

NUMPY_AVX512 = "X86_V4 AVX512_ICL AVX512_SPR"
"""numpy 2.4's dispatch groups above x86-64-v3 (``numpy.show_runtime()``)."""

OPENBLAS_CORE = "Haswell"


def _cpu_flags() -> set[str]:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("flags"):
                return set(line.split(":", 1)[1].split())
    except OSError:
        pass
    return set()


def _numpy_names_known() -> bool:
    try:
        major, minor = (int(p) for p in metadata.version("numpy").split(".")[:2])
    except (metadata.PackageNotFoundError, ValueError):
        return False
    return (major, minor) >= (2, 4)


def settings() -> dict[str, str]:
    """The variables :func:`pin` sets on this machine (name -> value)."""
    out: dict[str, str] = {}
    x86 = platform.machine().lower() in ("x86_64", "amd64")
    if x86 and _numpy_names_known():
        out["NPY_DISABLE_CPU_FEATURES"] = NUMPY_AVX512
    if x86 and {"avx2", "fma"} <= _cpu_flags():
        out["OPENBLAS_CORETYPE"] = OPENBLAS_CORE
    return out


def pin() -> dict[str, str]:
    """Set :func:`settings`' variables where they are unset; returns those set now. Warns
    if numpy was loaded before and runs AVX-512 code (its results may then differ in the
    last bit from a machine without AVX-512)."""
    done = {}
    for k, v in settings().items():
        if k not in os.environ:
            os.environ[k] = v
            done[k] = v
    wide = [f for f in describe().get("numpy_dispatch", []) if f not in ("X86_V2", "X86_V3")]
    if wide and "NPY_DISABLE_CPU_FEATURES" in done:
        import warnings

        warnings.warn(f"numpy was imported before sfx and runs {' '.join(wide)} code: its "
                      "float64 results can differ in the last bit from an AVX2 machine's. "
                      "Import sfx first, or set NPY_DISABLE_CPU_FEATURES="
                      f"'{NUMPY_AVX512}' before starting Python", RuntimeWarning, stacklevel=3)
    return done


def describe() -> dict[str, list[str] | str]:
    """What numpy runs (its dispatched instruction-set groups in use) and the variables."""
    out: dict[str, list[str] | str] = {k: os.environ.get(k, "") for k in
                              ("NPY_DISABLE_CPU_FEATURES", "OPENBLAS_CORETYPE")}
    if "numpy" in sys.modules:
        try:
            from numpy._core import _multiarray_umath as mu
        except ImportError:  # numpy 1.x
            from numpy.core import _multiarray_umath as mu
        out["numpy_dispatch"] = [f for f in mu.__cpu_dispatch__ if mu.__cpu_features__.get(f)]
    return out
