"""The thin layer between a problem and the compiled roadmap: its kernels, typed once.

:func:`kernels_of` reads what the two contracts offer, and nothing else:

* ``problem.collision.compiled()`` (:class:`~sfx.collision.CompiledKernel`):
  ``hits(x, *arrays) -> bool`` for one flat configuration and, where the backend has an
  exact edge test, ``segment(a, b, *arrays) -> bool``, which replaces sampled edge states;
* ``problem.model.compiled_energy()`` (:class:`~sfx.objects.CompiledEnergy`):
  ``energy(x, *arrays) -> float`` (J; Eq. 1, 2, m g z).

A collision test without a compiled kernel, or a model without a compiled energy, is
still planned: the roadmap then calls ``in_collision`` (or ``energy``) once per batch
with all the batch's states, and :attr:`ProblemKernels.fallback` says why.

**Compiled once, not once per process.** The roadmap's functions that call a kernel take
it as a numba *first-class function* (:class:`numba.types.FunctionType`, a typed function
pointer) rather than as a dispatcher: numba cannot cache a function compiled for a
dispatcher argument (each process recompiled them: 4-14 s measured on this machine),
but it caches one compiled for a function type, which depends only on the kernel's
argument types. :func:`call` compiles (or loads from numba's on-disk cache) the overload
for those types and calls it; kernels of the same argument types share it. The cost is
one indirect call per kernel call (20 ns on the hook's 1.7 us kernel).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numba import njit, typeof, types

__all__ = ["Fn", "ProblemKernels", "call", "first_class", "kernels_of"]


@dataclass(frozen=True)
class Fn:
    """A compiled function passed as a first-class function: the dispatcher ``fn``, its
    function type ``type``, and the arrays ``args`` it is called with after its leading
    configuration arguments."""

    fn: Any
    type: Any
    args: tuple[Any, ...]

    def __call__(self, *x: np.ndarray) -> Any:
        return self.fn(*x, *self.args)


def first_class(fn: Any, args: tuple[Any, ...], n_states: int = 1) -> Fn:
    """``fn(x_1, .., x_n, *args)`` (``x_i`` float64[::1] configurations) typed as a
    first-class function of those argument types (``fn`` compiled, or loaded from its
    cache, for them)."""
    row = types.float64[::1]
    argtys = (row,) * n_states + tuple(typeof(a) for a in args)
    fn.compile(argtys)
    restype = fn.overloads[argtys].signature.return_type
    return Fn(fn, types.FunctionType(restype(*argtys)), tuple(args))


_ENTRIES: dict[tuple[Any, ...], Any] = {}


def _key(a: Any) -> Any:
    """What numba's type of ``a`` depends on, cheaply (``typeof`` costs ~10 us a call)."""
    if isinstance(a, np.ndarray):
        return (a.dtype.num, a.ndim, a.flags.c_contiguous, a.flags.f_contiguous,
                a.flags.writeable)
    if isinstance(a, Fn):
        return a.type
    return type(a)


def call(disp: Any, *args: Any) -> Any:
    """``disp(*args)`` with every :class:`Fn` argument passed as its function (typed as
    :attr:`Fn.type`) and its arrays (a tuple) after it; compiled for these argument
    types once per process, and cached on disk by numba across processes."""
    key = (disp, *map(_key, args))
    entry = _ENTRIES.get(key)
    if entry is None:
        tys: list[Any] = []
        for a in args:
            tys += [a.type, typeof(a.args)] if isinstance(a, Fn) else [typeof(a)]
        sig = tuple(tys)
        disp.compile(sig)
        entry = _ENTRIES[key] = disp.overloads[sig].entry_point
    vals: list[Any] = []
    for a in args:
        if isinstance(a, Fn):
            vals += [a.fn, a.args]
        else:
            vals.append(a)
    return entry(*vals)


@njit(cache=True)
def no_hits(x) -> bool:
    """Placeholder where the collision test has no compiled kernel (never called: every
    state is checked by batched ``in_collision`` calls)."""
    return True


@njit(cache=True)
def no_segment(a, b) -> bool:
    """Placeholder where the collision test has no exact segment test (never called)."""
    return False


@njit(cache=True)
def no_energy(x) -> float:
    """Placeholder where the model has no compiled energy (never called)."""
    return np.inf


@dataclass(frozen=True)
class ProblemKernels:
    """A problem's kernels as first-class functions (module docstring).

    Attributes
    ----------
    hits, segment, energy : :class:`Fn` (placeholders where a kernel is missing).
    compiled_hits : the collision test has a compiled kernel (else batched calls).
    compiled_energy : the model has a compiled energy (else batched ``model.energy``).
    exact : ``segment`` is the collision test's exact edge test.
    endpoint_exact : the model's ``edge_max_at_endpoints``.
    collision : the collision test's class name (messages).
    fallback : empty, or what runs in batched Python calls and why.
    """

    hits: Fn
    segment: Fn
    energy: Fn
    compiled_hits: bool
    compiled_energy: bool
    exact: bool
    endpoint_exact: bool
    collision: str
    fallback: str

    @property
    def compiled(self) -> bool:
        """Every kernel is compiled (no batched Python calls)."""
        return self.compiled_hits and self.compiled_energy


def kernels_of(problem: Any) -> ProblemKernels:
    """The kernels of ``problem`` (module docstring)."""
    col, model = problem.collision, problem.model
    name = type(col).__name__
    kernel = col.compiled()
    ce = model.compiled_energy()
    why = []
    if kernel is None:
        why.append(f"collision: {name} has no compiled kernel: batched in_collision calls")
    if ce is None:
        why.append(f"energy: {type(model).__name__} has no compiled energy: batched "
                   "model.energy calls")
    hits = first_class(kernel.hits, kernel.arrays) if kernel is not None else \
        first_class(no_hits, ())
    exact = kernel is not None and kernel.segment is not None
    seg = first_class(kernel.segment, kernel.arrays, 2) if exact else \
        first_class(no_segment, (), 2)
    energy = first_class(ce.energy, ce.arrays) if ce is not None else first_class(no_energy, ())
    return ProblemKernels(hits, seg, energy, kernel is not None, ce is not None, exact,
                          bool(model.edge_max_at_endpoints), name, "; ".join(why))
