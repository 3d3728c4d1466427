"""One physics source, compiled by Warp, by Taichi, and run by NumPy.

The formulas and the per-particle loop bodies of gpusph are written once, as plain Python functions in
``gpusph.physics`` and ``gpusph.backends.loops``. They use a small vocabulary of names that each compiler
binds to its own primitives:

    real(x)        the floating-point type of the run (float32 or float64): every literal is ``real(0.5)``
    to_int(x)      cast to a 32-bit integer (truncation)
    vec3(x, y, z)  a 3-vector of ``real``
    sqrt, pow, floor, fabs, fmin, fmax, dot
    static(c)      compile-time branch elimination (``wp.static`` / ``ti.static``)
    atomic_inc(a, k)  returns a[k] and adds 1 to it (only used by the grid's counting sort)

and module-level constants that select the scene's configuration (``DIM``, ``PERIODIC_X``, ``USE_BALSARA``,
...). Rebinding is ``types.FunctionType(f.__code__, namespace)``: the function's code stays the same, the
names it reads come from a namespace built for one configuration. Because every function of a build shares
one namespace dict, a shared function calls another through the namespace and gets the compiled version.

Each backend turns the rebound functions into device functions (``wp.func`` / ``ti.func``) and wraps the
per-particle ("item") functions into kernels generated from a :class:`KernelSpec`, so a kernel's signature is
written once too. Loop variables that are reassigned inside loops must be declared with a type,
``k = int(0)`` / ``x = real(0.0)``, as Warp requires for dynamic loops.
"""

from __future__ import annotations

import itertools
import linecache
import types
from dataclasses import dataclass
from typing import Callable, Sequence

# Argument kinds of kernel specs: arrays of real, of vec3 (of real) and of int32.
REAL_ARRAY = "real"
VEC_ARRAY = "vec"
INT_ARRAY = "int"


def shared(*array_args: str):
    """Mark a function as shared source and name its array arguments.

    Taichi passes arrays to ``ti.func`` by reference only when they are annotated ``ti.template()``; Warp
    needs every argument annotated (``typing.Any`` makes the function generic). The list of array arguments
    is the only per-function fact that the compilers need beyond the code itself.
    """

    def mark(f: Callable) -> Callable:
        f.gpusph_array_args = tuple(array_args)
        return f

    return mark


def rebind(f: Callable, namespace: dict, annotations: dict | None = None) -> Callable:
    """A copy of ``f`` that reads its global names from ``namespace``."""
    g = types.FunctionType(f.__code__, namespace, f.__name__, f.__defaults__, f.__closure__)
    g.__qualname__ = f.__qualname__
    g.__module__ = namespace.get("__name__", f.__module__)
    g.__doc__ = f.__doc__
    g.__annotations__ = dict(annotations or {})
    return g


def argument_names(f: Callable) -> tuple[str, ...]:
    code = f.__code__
    return code.co_varnames[: code.co_argcount]


@dataclass(frozen=True)
class KernelSpec:
    """A kernel: ``for i in range(n): item(i, *args)``, with the kinds of the array arguments."""

    name: str
    item: str  # name of the shared item function, called as item(i, *args)
    args: Sequence[tuple[str, str]]  # (argument name, REAL_ARRAY | VEC_ARRAY | INT_ARRAY)


_generated = itertools.count()


def exec_generated(source: str, namespace: dict, name: str) -> Callable:
    """Define function ``name`` from generated ``source`` in ``namespace``.

    Both Warp and Taichi read a function's source with ``inspect``; registering the text in ``linecache``
    under a unique pseudo file name makes generated kernels look like ordinary ones to them.
    """
    filename = f"<gpusph-generated-{name}-{next(_generated)}>"
    linecache.cache[filename] = (len(source), None, source.splitlines(True), filename)
    exec(compile(source, filename, "exec", dont_inherit=True), namespace)
    return namespace[name]


def kernel_source(spec: KernelSpec, annotation: Callable[[str], str], head: str, call_indent: str) -> str:
    """Source of a kernel for ``spec``: ``head`` opens the parallel loop over ``i`` (it may use ``n``)."""
    params = ", ".join(f"{arg}: {annotation(kind)}" for arg, kind in spec.args)
    call_args = ", ".join(arg for arg, _ in spec.args)
    return (
        f"def {spec.name}(n: {annotation('n')}, {params}):\n"
        f"{head}"
        f"{call_indent}{spec.item}(i, {call_args})\n"
    )


def build_namespace(modules: Sequence[types.ModuleType], binds: dict, module_name: str) -> dict:
    """A fresh namespace: the shared modules' globals (constants), then the compiler's names on top."""
    namespace: dict = {"__name__": module_name, "__builtins__": __builtins__}
    for module in modules:
        namespace.update({k: v for k, v in vars(module).items() if not k.startswith("__")})
    namespace.update(binds)
    return namespace


def shared_functions(modules: Sequence[types.ModuleType]) -> list[Callable]:
    """All shared functions of ``modules`` in definition order (callees are defined before callers)."""
    found = []
    for module in modules:
        for value in vars(module).values():
            if callable(value) and hasattr(value, "gpusph_array_args") and value.__module__ == module.__name__:
                found.append(value)
    return found
