"""One physics source, compiled by Warp, by Taichi, and run by NumPy.

The formulas (``gpusph.physics``) and the loop bodies (``gpusph.source``) are plain Python functions written
once with a small vocabulary of names that each compiler binds to its own primitives (:data:`VOCABULARY`):

    real(x)          the floating-point type of the run (float32 or float64): every literal is ``real(0.5)``
    to_int(x)        cast to a 32-bit integer (truncation)
    vec3(x, y, z)    a 3-vector of ``real``;  vec2i(a, b), vec4i(a, b, c, d) two and four ints
    sqrt, pow, exp, floor, fabs, fmin, fmax, dot, cross
    static(c)        compile-time branch elimination (``wp.static`` / ``ti.static``)
    atomic_inc(a, k) returns a[k] and adds 1 to it (the grid's counting sort; the limiter's count of its
                     signals, read only as changed or not)
    atomic_max(a, k, v) a[k] = max(a[k], v) on int32 (only the time-step limiter's wake-up uses it: the
                     result does not depend on the order)

plus the configuration's compile-time constants (``DIM``, ``PERIODIC_X``, ``USE_BALSARA``, ...) and the
run-time parameter indices of :mod:`gpusph.source.fields`. Rebinding is ``types.FunctionType(f.__code__,
namespace)``: the code stays the same, the names it reads come from a namespace built for one configuration;
every function of a build shares that namespace, so one shared function calls another's compiled version.

Two kinds of shared function:

- ``@shared``: a formula. Its arguments are scalars and vectors, and the run-time parameter rows ``params``
  and ``iparams`` where it reads them.
- ``@loop``: a loop body or a helper of one. Every argument named like a field of
  :data:`gpusph.source.fields.FIELDS` is that particle array; ``@launch`` makes a loop body a kernel,
  ``launch(i, ...)`` run for every i, whose signature is the ``def`` itself.

The neighbour walk is written once, as a marker::

    for j in neighbours(x_i, radius):            # every j that may have r_ij < radius
        ...
    for j in neighbours_symmetric(x_i, h_i):     # every j that may have r_ij < max(h_i, h_j)
        ...

which :func:`expand_walks` turns into the hash-grid walk (``cell_span`` / ``row_pieces`` of
``gpusph.source.grid_loops``: on every level of the grid, the x-rows of cells the sphere cuts, each row one
contiguous run of particles; the name ``LEVEL_REACH`` in the radius is the walked level's largest h)
for the device compilers, and into a brute-force loop over all particles for the NumPy binding; a symmetric
walk searches each level out to its largest h and skips the cells whose largest h (``cell_h_max``) cannot
reach x_i. The function holding a walk must take ``cell_start``, ``cell_end``, ``params`` and ``iparams`` (a
symmetric walk also ``cell_h_max``). Loop variables that are
reassigned inside loops are declared with a type, ``k = int(0)`` / ``x = real(0.0)``, as Warp requires.
"""

from __future__ import annotations

import ast
import inspect
import itertools
import linecache
import textwrap
import types
from typing import Callable, Iterable, Sequence

from .fields import FIELDS

# the names every compiler binds (checked when a backend compiles); COALESCED: whether the device reads memory
# fastest where neighbouring threads read neighbouring elements (a GPU) rather than each thread its own run (a CPU)
VOCABULARY = ("real", "to_int", "vec3", "vec2i", "vec4i", "sqrt", "pow", "exp", "floor", "fabs", "fmin", "fmax", "dot",
              "cross", "static", "atomic_inc", "atomic_max", "COALESCED")

FORMULA = "formula"
LOOP = "loop"
WALK_ARGUMENTS = ("cell_start", "cell_end", "params", "iparams")
SYMMETRIC_WALK_ARGUMENTS = WALK_ARGUMENTS + ("cell_h_max",)
SYMMETRIC_WALK = "neighbours_symmetric"
WALKS = ("neighbours", SYMMETRIC_WALK)
PARAMETER_ROWS = ("params", "iparams")


def argument_names(f: Callable) -> tuple[str, ...]:
    code = f.__code__
    return code.co_varnames[: code.co_argcount]


def shared(f: Callable) -> Callable:
    """Mark a formula as shared source (its only array arguments are the parameter rows)."""
    f.gpusph_kind = FORMULA
    return f


def loop(f: Callable) -> Callable:
    """Mark a loop body (or a helper of one) as shared source: arguments named like fields are arrays."""
    f.gpusph_kind = LOOP
    return f


def launch(f: Callable | None = None, *, when: str | None = None, eager: bool = True,
           images: bool = False) -> Callable:
    """Mark a loop body as a kernel of the same name: ``for i in range(n): f(i, *arrays)``; ``when`` (a
    ``KernelConfig`` property) compiles it only into the configurations that launch it; ``eager = False``
    leaves it, where a framework compiles at first launch, to its first launch (a diagnostic no step makes)
    instead of compiling it with the configuration; ``images``: an image maker's configuration
    (``KernelConfig.images``: the grid and the pixels, no step) compiles it too."""
    if f is None:
        return lambda g: launch(g, when=when, eager=eager, images=images)
    f = loop(f)
    f.gpusph_launch = True
    f.gpusph_when = when
    f.gpusph_eager = eager
    f.gpusph_images = images
    return f


ACTIVE_LIST = "active_list"


def active(f: Callable) -> Callable:
    """Mark a kernel as launched also over the active list alone (individual time steps): thread k runs
    ``f(active_list[k], ...)``. Its compiled name is ``active_name(f.__name__)``."""
    f.gpusph_active = True
    return f


def active_name(name: str) -> str:
    return f"{name}_active"


def array_arguments(f: Callable) -> tuple[str, ...]:
    """The arguments of a shared function that are arrays (Taichi passes them as ``ti.template()``)."""
    names = argument_names(f)
    if hasattr(f, "gpusph_arrays"):  # a generated function names its own
        return tuple(f.gpusph_arrays)
    if getattr(f, "gpusph_kind", FORMULA) == LOOP:
        return tuple(a for a in names if a in FIELDS)
    return tuple(a for a in names if a in PARAMETER_ROWS)


def rebind(f: Callable, namespace: dict, annotations: dict | None = None) -> Callable:
    """A copy of ``f`` that reads its global names from ``namespace``."""
    g = types.FunctionType(f.__code__, namespace, f.__name__, f.__defaults__, f.__closure__)
    g.__qualname__ = f.__qualname__
    g.__module__ = namespace.get("__name__", f.__module__)
    g.__doc__ = f.__doc__
    g.__annotations__ = dict(annotations or {})
    _copy_marks(f, g)
    return g


def _copy_marks(f: Callable, g: Callable) -> None:
    for attribute in ("gpusph_kind", "gpusph_launch", "gpusph_arrays", "gpusph_active", "gpusph_when",
                      "gpusph_eager", "gpusph_images"):
        if hasattr(f, attribute):
            setattr(g, attribute, getattr(f, attribute))


_generated = itertools.count()


def exec_generated(source: str, namespace: dict, name: str) -> Callable:
    """Define function ``name`` from generated ``source`` in ``namespace``.

    Both Warp and Taichi read a function's source with ``inspect``; registering the text in ``linecache``
    under a unique pseudo file name makes generated functions look like ordinary ones to them.
    """
    filename = f"<gpusph-generated-{name}-{next(_generated)}>"
    linecache.cache[filename] = (len(source), None, source.splitlines(True), filename)
    exec(compile(source, filename, "exec", dont_inherit=True), namespace)
    return namespace[name]


# ------------------------------------------------------------------------------------------ the neighbour walk
GRID_WALK = "grid"
BRUTE_FORCE_WALK = "brute-force"


def _walk_nest(target: ast.expr, centre: ast.expr, radius: ast.expr, body: list, walk: str, tag: int,
               levels: bool = True, skin: bool = True, symmetric: bool = False,
               lane: ast.expr | None = None) -> ast.For | list:
    """The loops that visit every candidate j of the sphere (centre, radius): over the grid's levels (or its
    one level, ``levels`` off), each radius grown by P_WALK_SKIN where the grid is kept over sub-steps
    (``skin``). ``symmetric``: ``radius`` is h_i, the sphere on each level max(h_i, the level's largest h),
    the cells that cannot hold a j with r_ij < max(h_i, h_j) left out at the ends of each row. ``lane``: the
    walk is one of I_WALK_LANES threads' share (``gpusph.source.lanes``): the rows of every level are dealt out
    to the lanes in turn (the brute-force walk deals out the candidates), and this walk visits lane ``lane``'s."""
    if walk == BRUTE_FORCE_WALK:  # every particle is a candidate: iparams[I_N] of them
        template = f"for {ast.unparse(target)} in range(iparams[I_N]):\n    pass\n"
        if lane is not None:
            template = (f"for {ast.unparse(target)} in range(iparams[I_N]):\n"
                        f"    if {ast.unparse(target)} % iparams[I_WALK_LANES] == {ast.unparse(lane)}:\n"
                        f"        pass\n")
        return _fill(ast.parse(template).body, body)
    level, cell_y, cell_z, part, pieces, reach, rows_y, rows_z, begin, end, dealt, trims, edges = (
        f"walk_{name}_{tag}" for name in ("level", "cell_y", "cell_z", "part", "pieces", "radius", "rows_y",
                                          "rows_z", "begin", "end", "dealt", "trims", "edges"))
    c = ast.unparse(centre)
    h_i = ast.unparse(radius)
    if symmetric:
        radius = ast.parse(f"fmax({h_i}, LEVEL_REACH)", mode="eval").body
    trim = f"{h_i}, {trims}, " if symmetric else "real(0.0), 0, "
    h_max_cells = "cell_h_max" if symmetric else "cell_start"  # the plain walk's is never read
    # the radius on each level (LEVEL_REACH: that level's largest h), and as much farther as particles may
    # have drifted since the grid was built (P_WALK_SKIN)
    r = ast.unparse(_LevelReach(level if levels else "0").visit(radius))
    if skin:
        r = f"({r}) + params[P_WALK_SKIN]"
    # the (y, z) cells the sphere overlaps, once per level; per x-row its pieces (two where a periodic x axis
    # wraps the row), each one contiguous run of particles
    row_body = (
        f"{pieces} = row_pieces({c}, {reach}, {trim}{level}, {cell_y}, {cell_z}, {rows_y}, {rows_z}, {edges},"
        f" cell_start, cell_end, {h_max_cells}, params, iparams)\n"
        f"for {part} in range(1 + PERIODIC_X):\n"
        f"    {begin} = int({pieces}[0])\n"
        f"    {end} = int({pieces}[1])\n"
        f"    if {part} == 1:\n"
        f"        {begin} = {pieces}[2]\n"
        f"        {end} = {pieces}[3]\n"
        f"    for {ast.unparse(target)} in range({begin}, {end}):\n"
        f"        pass\n"
    )
    if lane is not None:  # this lane's rows: every I_WALK_LANES-th, counted over the levels
        row_body = (f"if {dealt} == {ast.unparse(lane)}:\n" + textwrap.indent(row_body, "    ")
                    + f"{dealt} += 1\nif {dealt} == iparams[I_WALK_LANES]:\n    {dealt} = 0\n")
    # a symmetric walk trims each row's ends to the cells whose largest h reaches x_i where the cell test is
    # on, and not on a level whose largest h is at most h_i (every cell the chord cuts reaches there): decided
    # once per level
    level_test = (f"{trims} = int(iparams[I_CELL_TEST])\nif {h_i} >= level_reach({level}, params):\n    {trims} = 0\n"
                  if symmetric else "")
    # the level's cell lengths, once per level: a row's geometry then needs no division
    cell_lengths = ", ".join(f"real(1.0) / params[P_INV_CELL_X + 3 * {level} + {axis}]" for axis in range(3))
    rows = level_test + (
        f"{edges} = vec3({cell_lengths})\n"
        f"{rows_y} = cell_span({c}[1], {reach}, 1, {level}, params, iparams)\n"
        f"{rows_z} = cell_span({c}[2], {reach}, 2, {level}, params, iparams)\n"
        f"for {cell_z} in range({rows_z}[0], {rows_z}[1] + 1):\n"
        f"    for {cell_y} in range({rows_y}[0], {rows_y}[1] + 1):\n"
        + textwrap.indent(row_body, "        ")
    )
    if not levels:  # the single grid
        template = rows.replace(reach, r).replace(level, "0")
    else:
        template = f"for {level} in range(iparams[I_LEVELS]):\n    {reach} = {r}\n" + textwrap.indent(rows, "    ")
    if lane is not None:
        template = f"{dealt} = int(0)\n" + template
    return _fill(ast.parse(template).body, body)


def _fill(nest: list, body: list) -> list:
    """Put the walk's body in the nest's one placeholder, the innermost loop (or test) whose body is ``pass``."""
    holders = [node for statement in nest for node in ast.walk(statement) if isinstance(node, (ast.For, ast.If))
               and len(node.body) == 1 and isinstance(node.body[0], ast.Pass)]
    if len(holders) != 1:
        raise AssertionError("a walk nest has one placeholder loop")
    holders[0].body = body
    return nest if len(nest) > 1 else nest[0]


class _LevelReach(ast.NodeTransformer):
    """``LEVEL_REACH`` in a walk's radius: the largest h of the level being walked."""

    def __init__(self, level: str):
        self.level = level

    def visit_Name(self, node: ast.Name):
        if node.id == "LEVEL_REACH":
            return ast.parse(f"level_reach({self.level}, params)", mode="eval").body
        return node


class _ExpandWalks(ast.NodeTransformer):
    def __init__(self, walk: str, levels: bool, skin: bool):
        self.walk, self.levels, self.skin = walk, levels, skin
        self.count = 0
        self.symmetric = False

    def visit_For(self, node: ast.For):
        self.generic_visit(node)
        call = node.iter
        if not (isinstance(call, ast.Call) and isinstance(call.func, ast.Name) and call.func.id in WALKS):
            return node
        lanes = [k for k in call.keywords if k.arg == "lane"]
        if len(call.args) != 2 or len(lanes) != len(call.keywords) or node.orelse:
            raise SyntaxError(f"the neighbour walk is 'for j in {call.func.id}(centre, radius):' (or with "
                              "lane=...) with no else")
        self.count += 1
        symmetric = call.func.id == SYMMETRIC_WALK
        self.symmetric |= symmetric
        return _walk_nest(node.target, call.args[0], call.args[1], node.body, self.walk, self.count, self.levels,
                          self.skin, symmetric, lanes[0].value if lanes else None)


def expand_walks(f: Callable, walk: str = GRID_WALK, levels: bool = True, skin: bool = True) -> Callable:
    """``f`` with every ``for j in neighbours(centre, radius):`` and ``neighbours_symmetric(centre, h)``
    expanded (``f`` itself if it has none): over the grid's levels unless ``levels`` is off, the radius grown by
    the grid's skin where ``skin`` is on."""
    try:
        source = textwrap.dedent(inspect.getsource(f))
    except (OSError, TypeError):
        return f
    if not any(f"{name}(" in source for name in WALKS):
        return f
    tree = ast.parse(source)
    definition = tree.body[0]
    definition.decorator_list = []
    expander = _ExpandWalks(walk, levels, skin)
    expander.visit(definition)
    if expander.count == 0:
        return f
    needed = SYMMETRIC_WALK_ARGUMENTS if expander.symmetric else WALK_ARGUMENTS
    missing = [a for a in needed if a not in argument_names(f)]
    if missing:
        raise TypeError(f"{f.__name__} walks the neighbours but does not take {', '.join(missing)}")
    ast.fix_missing_locations(tree)
    expanded = exec_generated(ast.unparse(tree) + "\n", {}, f.__name__)
    _copy_marks(f, expanded)
    return expanded


# ------------------------------------------------------------------------------------------------ kernels
def kernel_source(item: Callable, kinds: dict[str, str], annotation: Callable[[str], str], head: str,
                  call_indent: str, name: str | None = None, over: str | None = None) -> str:
    """Source of the kernel that runs ``item(i, *arrays)`` for every i: its arrays are the item's own
    arguments after the index, their kinds from ``kinds`` (the field table); ``head`` opens the parallel loop
    over the thread index named ``{i}`` (it may use ``n``). With ``over`` (an index array's name) the loop runs
    over k and ``i = over[k]``: the kernel takes that array first."""
    arrays = argument_names(item)[1:]
    params = ", ".join(f"{arg}: {annotation(kinds[arg])}" for arg in ((over,) if over else ()) + arrays)
    index = f"{over}[k]" if over else "i"
    head = head.format(i="k" if over else "i")
    return (
        f"def {name or item.__name__ + '_kernel'}(n: {annotation('n')}, {params}):\n"
        f"{head}"
        f"{call_indent}{item.__name__}({index}, {', '.join(arrays)})\n"
    )


def build_namespace(modules: Sequence[types.ModuleType], binds: dict, module_name: str) -> dict:
    """A fresh namespace: the shared modules' globals (constants), then the compiler's names on top."""
    namespace: dict = {"__name__": module_name, "__builtins__": __builtins__}
    for module in modules:
        namespace.update({k: v for k, v in vars(module).items() if not k.startswith("__")})
    namespace.update(binds)
    return namespace


def shared_functions(modules: Iterable[types.ModuleType]) -> list[Callable]:
    """All shared functions defined in ``modules``, in definition order (callees before callers)."""
    found = []
    for module in modules:
        for value in vars(module).values():
            if callable(value) and hasattr(value, "gpusph_kind") and value.__module__ == module.__name__:
                found.append(value)
    return found

