"""One particle's neighbour walk dealt out to several threads ("lanes"), for sub-steps with few active particles.

On a GPU a pass over K active particles costs the time of its longest walk, one thread visiting its candidates
one after the other, each a few dependent memory reads: where K is small (the deepest time bins of a blast's
hot centre) the pass costs as much at K = 1,000 as at K = 100,000. A kernel marked ``@lanes`` (a loop body
with one top-level neighbour walk) is also compiled as two kernels that spread each walk over I_WALK_LANES
threads:

- ``NAME_lanes``, thread t = k * lanes + lane for the k-th active particle: the kernel's statements before the
  walk, then the walk over every lanes-th row of the grid (``codegen._walk_nest`` with ``lane``), and this
  lane's part of each *accumulator* written to the lane arrays (``lane_real``, ``lane_vec``, ``lane_int``:
  accumulator a of lane slot t at a * I_LANE_SLOTS + t, so that neighbouring threads write neighbouring words);
- ``NAME_lanes_finish``, one thread per active particle: the statements before the walk again, the lanes'
  parts combined in lane order, then the statements after the walk.

An accumulator is a name the walk's body changes that is set before the walk; how its parts combine is read from
how the body changes it: ``x += e``, ``x -= e``, ``x = x + e``, ``x = x - e`` are sums (lanes other than the
first start from zero, so the value set before the walk counts once), ``x = fmax(x, e)`` and ``x = fmin(x, e)``
maxima and minima (every lane starts from the value set before). Its kind comes from the constructor of its
first assignment (``real(...)``, ``int(...)``, ``vec3(...)``), the convention Warp already asks of loop
variables. A walk body that changes an accumulator any other way, statements before the walk that write an
array, or statements after it that read a name only the walk's body sets, are refused when the kernel is
generated. Every run stays deterministic (the parts are added in lane order), but a sum over lanes rounds
differently from one thread's sum: the lanes change the last bits where they are used.
"""

from __future__ import annotations

import ast
import inspect
import textwrap
from dataclasses import dataclass
from typing import Callable

from . import codegen
from .fields import INT, REAL, VEC

LANES_SUFFIX = "_lanes"
FINISH_SUFFIX = "_lanes_finish"
LANE_ARRAYS = {REAL: "lane_real", VEC: "lane_vec", INT: "lane_int"}
CONSTRUCTORS = {"real": REAL, "int": INT, "vec3": VEC}
SUM, MAX, MIN = "sum", "max", "min"
COMBINE = {MAX: "fmax", MIN: "fmin"}


def lanes(f: Callable) -> Callable:
    """Mark a kernel's loop body as also compiled with its walk dealt out to lanes (``lane_items``)."""
    f.gpusph_lanes = True
    return f


@dataclass(frozen=True)
class Accumulator:
    name: str
    kind: str  # REAL, VEC or INT
    op: str  # SUM, MAX or MIN
    slot: int  # its place among the accumulators of its kind in the lane arrays


@dataclass(frozen=True)
class SplitWalk:
    """A loop body cut at its walk: the arguments, the statements before, the walk, the statements after."""

    name: str
    arguments: list[str]
    before: list[ast.stmt]
    walk: ast.For
    after: list[ast.stmt]
    accumulators: list[Accumulator]


def _assigned(statements: list[ast.stmt]) -> list[tuple[str, ast.stmt]]:
    """(name, statement) for every assignment to a plain name in ``statements``, nested ones included."""
    found = []
    for statement in statements:
        for node in ast.walk(statement):
            if isinstance(node, ast.Assign):
                found += [(t.id, node) for t in node.targets if isinstance(t, ast.Name)]
            elif isinstance(node, ast.AugAssign) and isinstance(node.target, ast.Name):
                found.append((node.target.id, node))
    return found


def _combine_op(name: str, statement: ast.stmt) -> str | None:
    """How an assignment in the walk changes accumulator ``name``: SUM, MAX, MIN or None (not a reduction)."""
    if isinstance(statement, ast.AugAssign):
        return SUM if isinstance(statement.op, (ast.Add, ast.Sub)) else None
    value = statement.value
    if (isinstance(value, ast.BinOp) and isinstance(value.op, (ast.Add, ast.Sub))
            and isinstance(value.left, ast.Name) and value.left.id == name
            and name not in {n.id for n in ast.walk(value.right) if isinstance(n, ast.Name)}):
        return SUM
    if (isinstance(value, ast.Call) and isinstance(value.func, ast.Name) and value.func.id in ("fmax", "fmin")
            and len(value.args) == 2 and isinstance(value.args[0], ast.Name) and value.args[0].id == name
            and name not in {n.id for n in ast.walk(value.args[1]) if isinstance(n, ast.Name)}):
        return MAX if value.func.id == "fmax" else MIN
    return None


def split_walk(f: Callable) -> SplitWalk:
    """``f``'s body cut at its one top-level neighbour walk, with the walk's accumulators (see the module)."""
    definition = ast.parse(textwrap.dedent(inspect.getsource(f))).body[0]
    body = list(definition.body)
    if body and isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant):
        body = body[1:]  # the docstring
    walks = [k for k, s in enumerate(body) if isinstance(s, ast.For) and isinstance(s.iter, ast.Call)
             and isinstance(s.iter.func, ast.Name) and s.iter.func.id in codegen.WALKS]
    if len(walks) != 1:
        raise SyntaxError(f"{f.__name__}: a kernel dealt out to lanes has one neighbour walk at its top level")
    k = walks[0]
    before, walk, after = body[:k], body[k], body[k + 1:]
    writes = [node for s in before for node in ast.walk(s)
              if isinstance(node, (ast.Assign, ast.AugAssign))
              and any(isinstance(t, ast.Subscript) for t in getattr(node, "targets", [getattr(node, "target", None)]))]
    if writes:
        raise SyntaxError(f"{f.__name__}: the statements before a walk dealt out to lanes write no array (they run "
                          "once per lane)")
    first_kind: dict[str, str | None] = {}
    for name, statement in _assigned(before):
        if name not in first_kind:
            value = statement.value if isinstance(statement, ast.Assign) else None
            constructor = (value.func.id if isinstance(value, ast.Call) and isinstance(value.func, ast.Name)
                           else None)
            first_kind[name] = CONSTRUCTORS.get(constructor)
    ops: dict[str, set] = {}
    walk_local = set()
    for name, statement in _assigned(walk.body):
        if name in first_kind:
            ops.setdefault(name, set()).add(_combine_op(name, statement))
        else:
            walk_local.add(name)
    accumulators, slots = [], {REAL: 0, VEC: 0, INT: 0}
    for name in ops:  # in the order the walk's body first changes them
        kind, found = first_kind[name], ops[name]
        if kind is None:
            raise SyntaxError(f"{f.__name__}: accumulator '{name}' is first set with real(...), int(...) or vec3(...)")
        if len(found) != 1 or None in found:
            raise SyntaxError(f"{f.__name__}: the walk changes accumulator '{name}' other than by one of +=, -=, "
                              "x = x + e, x = fmax(x, e), x = fmin(x, e)")
        accumulators.append(Accumulator(name, kind, found.pop(), slots[kind]))
        slots[kind] += 1
    read_after = {n.id for s in after for n in ast.walk(s) if isinstance(n, ast.Name)}
    leaked = sorted((walk_local - set(first_kind)) & read_after)
    if leaked:
        raise SyntaxError(f"{f.__name__}: the statements after a walk dealt out to lanes read {', '.join(leaked)}, "
                          "which only the walk's body sets")
    arguments = [a.arg for a in definition.args.args]
    return SplitWalk(f.__name__, arguments, before, walk, after, accumulators)


def slot_counts(items: list[Callable]) -> dict[str, int]:
    """Accumulators of each kind the lane arrays hold a row of, over the kernels ``items`` marked ``@lanes``."""
    counts = {REAL: 0, VEC: 0, INT: 0}
    for f in items:
        for kind in counts:
            counts[kind] = max(counts[kind], sum(a.kind == kind for a in split_walk(f).accumulators))
    return counts


def _lane_word(a: Accumulator, slot: str) -> str:
    return f"{LANE_ARRAYS[a.kind]}[{a.slot} * iparams[I_LANE_SLOTS] + {slot}]"


def _typed(a: Accumulator, value: str) -> str:
    """``value`` cast to the accumulator's kind (a loop variable's declaration, as Warp asks)."""
    if a.kind == VEC:
        return f"vec3({value}[0], {value}[1], {value}[2])"
    return f"{'real' if a.kind == REAL else 'int'}({value})"


def _function(name: str, index: str, arguments: list[str], head: str, statements: list[ast.stmt]) -> str:
    extra = [a for a in (codegen.ACTIVE_LIST, *LANE_ARRAYS.values()) if a not in arguments]
    source = f"def {name}({', '.join([index, *arguments[1:], *extra])}):\n" + textwrap.indent(head, "    ")
    module = ast.Module(body=statements, type_ignores=[])
    return source + textwrap.indent(ast.unparse(ast.fix_missing_locations(module)), "    ") + "\n"


def lane_items(f: Callable) -> list[Callable]:
    """The two loop bodies of ``f``'s walk dealt out to lanes (``NAME_lanes``, ``NAME_lanes_finish``), before
    their walks are expanded, marked as launches of configurations with ``walk_lanes``."""
    split = split_walk(f)
    i = split.arguments[0]
    sums = [a for a in split.accumulators if a.op == SUM]
    # the lane's share: the statements before, sums from zero on all but the first lane, the walk, the parts
    lane_head = ("walk_lanes = iparams[I_WALK_LANES]\n"
                 "walk_lane = t % walk_lanes\n"
                 f"{i} = {codegen.ACTIVE_LIST}[t // walk_lanes]\n")
    zero = "".join(f"    {a.name} = {a.name} - {a.name}\n" for a in sums)
    walk = ast.parse(ast.unparse(split.walk)).body[0]
    walk.iter.keywords = [ast.keyword(arg="lane", value=ast.Name(id="walk_lane", ctx=ast.Load()))]
    tail = ast.parse("".join(f"{_lane_word(a, 't')} = {a.name}\n" for a in split.accumulators) or "pass\n").body
    statements = list(split.before)
    if zero:
        statements += ast.parse("if walk_lane != 0:\n" + zero).body
    statements += [walk, *tail]
    share = _function(split.name + LANES_SUFFIX, "t", split.arguments, lane_head, statements)
    # the finish: the statements before, the parts combined in lane order, the statements after
    combine = ["walk_first = k * walk_lanes"]
    for a in split.accumulators:
        combine.append(f"{a.name} = {_typed(a, _lane_word(a, 'walk_first'))}")
    combine.append("for walk_lane in range(1, walk_lanes):")
    for a in split.accumulators:
        part = _lane_word(a, "walk_first + walk_lane")
        if a.op == SUM:
            combine.append(f"    {a.name} = {a.name} + {part}")
        else:
            combine.append(f"    {a.name} = {COMBINE[a.op]}({a.name}, {part})")
    if not split.accumulators:
        combine.append("    pass")
    finish_head = f"walk_lanes = iparams[I_WALK_LANES]\n{i} = {codegen.ACTIVE_LIST}[k]\n"
    statements = [*split.before, *ast.parse("\n".join(combine) + "\n").body, *split.after]
    finish = _function(split.name + FINISH_SUFFIX, "k", split.arguments, finish_head, statements)
    items = []
    for name, source in ((split.name + LANES_SUFFIX, share), (split.name + FINISH_SUFFIX, finish)):
        item = codegen.launch(codegen.exec_generated(source, {}, name), when="walk_lanes")
        items.append(item)
    return items
