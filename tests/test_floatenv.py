"""sfx pins numpy's and OpenBLAS's run-time kernel choice (sfx.floatenv) before they load,
so that results do not depend on the CPU model's instruction sets."""

from __future__ import annotations

import json
import os
import subprocess
import sys

from sfx import floatenv

_PROBE = ("import json, os, sfx, numpy\n"
          "from sfx import floatenv\n"
          "print(json.dumps({'env': {k: os.environ.get(k) for k in "
          "('NPY_DISABLE_CPU_FEATURES', 'OPENBLAS_CORETYPE')}, "
          "'dispatch': floatenv.describe()['numpy_dispatch']}))")


def _probe(**env: str) -> dict:
    e = {k: v for k, v in os.environ.items()
         if k not in ("NPY_DISABLE_CPU_FEATURES", "OPENBLAS_CORETYPE")}
    e.update(env)
    out = subprocess.run([sys.executable, "-c", _PROBE], env=e, capture_output=True,
                         text=True, check=True)
    assert "Warning" not in out.stderr, out.stderr
    return json.loads(out.stdout)


def test_import_sfx_pins_the_kernels_before_numpy_loads():
    got = _probe()
    assert got["env"] == {k: floatenv.settings().get(k) for k in got["env"]}
    if "NPY_DISABLE_CPU_FEATURES" in floatenv.settings():
        # numpy runs nothing wider than AVX2 (x86-64-v3), on any CPU
        assert set(got["dispatch"]) <= {"X86_V2", "X86_V3"}, got["dispatch"]


def test_a_users_setting_is_kept():
    got = _probe(OPENBLAS_CORETYPE="Sandybridge", NPY_DISABLE_CPU_FEATURES="X86_V3")
    assert got["env"] == {"NPY_DISABLE_CPU_FEATURES": "X86_V3", "OPENBLAS_CORETYPE": "Sandybridge"}
    if "NPY_DISABLE_CPU_FEATURES" in floatenv.settings():
        assert "X86_V3" not in got["dispatch"]
