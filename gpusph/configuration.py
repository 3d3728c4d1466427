"""What changes the generated code, and how one configuration's namespace is assembled and compiled.

A :class:`KernelConfig` lists everything compiled in: dimension, periodicity, smoothing kernel, formulation,
and the optional terms. Floats that only change values (gamma, alpha, ...) are run-time parameters, so
changing them does not recompile. :func:`assemble` puts together the shared source of one configuration: the
physics modules, the formulation's module bound by name (as the kernel shape and the cooling function are),
the loop bodies of ``gpusph.source`` and the reorder kernel generated from the field table, each function
passed through the compiler's ``compile_function`` after its neighbour walks are expanded. The device
backends and the NumPy binding (``gpusph.host``) both come through here.
"""

from __future__ import annotations

import contextlib
import hashlib
from dataclasses import astuple, dataclass
from typing import Any, Callable

from .errors import UserError
from .physics import PHYSICS_MODULES, kernels
from .physics import gravity as gravity_physics
from .physics.cooling import COOLING_FUNCTIONS
from .physics.formulations import NAMES as FORMULATIONS
from .physics.formulations import formulation as formulation_module
from .source import codegen, fields, grid_loops, images, integrate, lanes, passes, reduce, timebins, tree

SOURCE_MODULES = (grid_loops, passes, integrate, timebins, reduce)
GRAVITY_MODULES = (gravity_physics, tree)  # compiled in only where self-gravity is on
IMAGE_MODULES = (images,)  # compiled in only into an image maker's configuration
GRAVITY = ("none", "direct", "tree")
TREE_KEY_BITS = 30  # Morton key bits: TREE_KEY_BITS // dim per axis, and 2^30 is above every key (int32)


@dataclass(frozen=True)
class KernelConfig:
    """Everything that changes the generated code."""

    dim: int
    periodic: tuple[bool, bool, bool]
    kernel: str = "cubic"
    viscosity: bool = True
    balsara: bool = False
    formulation: str = "entropy"
    conduction: bool = False
    conduction_switch: str = "constant"  # constant | laplacian (physics.conduction)
    cooling: str = "none"
    viscosity_switch: str = "constant"  # constant | morris-monaghan | cullen-dehnen (physics.viscosity)
    reconstruction: bool = False
    thermal_timestep: bool = False
    energy_floor: bool = False
    individual_steps: bool = False  # power-of-two time bins (gpusph.source.timebins)
    grid_levels: bool = False  # a hierarchy of grids, one per octave of h (the walks loop over its levels)
    gravity: str = "none"  # self-gravity: none | direct | tree (gpusph.source.tree)
    images: bool = False  # an image maker's (gpusph.render.images): the grid and the pixels, no step
    distributed: bool = False  # one rank of an MPI run (gpusph.parallel): halo particles beside its own
    walk_lanes: bool = False  # the force pass also with its walk dealt out to lanes (gpusph.source.lanes)

    @property
    def uses_gravity(self) -> bool:
        return self.gravity != "none"

    @property
    def uses_tree(self) -> bool:
        return self.gravity == "tree"

    @property
    def global_steps(self) -> bool:
        """One time step for every particle (the kick-drift-kick of ``source.integrate``)."""
        return not self.individual_steps

    @property
    def launches_over_lists(self) -> bool:
        """The passes are also compiled over a list of particles (``codegen.active``): the active ones of
        individual time steps, a distributed rank's own."""
        return self.individual_steps or self.distributed

    @property
    def reorders_by_kind(self) -> bool:
        """The grid reorders its arrays one by one through a spare array per kind (``reorder_<kind>``): where
        memory counts (individual time steps carry many fields) and where the arrays are not a run's (images)."""
        return self.individual_steps or self.images

    @property
    def uses_alpha_switch(self) -> bool:
        """Each particle carries its own viscosity coefficient alpha_i."""
        return bool(self.viscosity and self.viscosity_switch != "constant")

    @property
    def uses_cullen_dehnen(self) -> bool:
        return bool(self.viscosity and self.viscosity_switch == "cullen-dehnen")

    @property
    def uses_conduction_switch(self) -> bool:
        """Each particle carries its own conduction coefficient alpha_u,i."""
        return bool(self.conduction and self.conduction_switch != "constant")

    @property
    def uses_signal_velocity(self) -> bool:
        """The force pass keeps each particle's signal velocity for a switch's decay time."""
        return self.uses_cullen_dehnen or self.uses_conduction_switch

    @property
    def uses_switches(self) -> bool:
        """A per-particle dissipation coefficient is advanced at the end of each step."""
        return self.uses_alpha_switch or self.uses_conduction_switch

    @property
    def uses_velocity_gradient(self) -> bool:
        """The density pass estimates the full velocity gradient (reconstruction, the Cullen & Dehnen switch)."""
        return self.uses_reconstruction or self.uses_cullen_dehnen

    @property
    def uses_reconstruction(self) -> bool:
        """The viscosity's reconstruction only acts where there is a viscosity to give the jump to."""
        return bool(self.reconstruction and self.viscosity)

    @property
    def scheme(self):
        """The formulation's module (``gpusph.physics.formulations``)."""
        if self.formulation not in FORMULATIONS:
            raise UserError(f"unknown formulation '{self.formulation}' (choose from {', '.join(FORMULATIONS)})")
        return formulation_module(self.formulation)

    def key(self) -> str:
        return hashlib.sha1(repr(astuple(self)).encode()).hexdigest()[:12]


def configuration_constants(config: KernelConfig) -> dict[str, Any]:
    """Compile-time names of a configuration (floats in float64; the source casts with real())."""
    if config.kernel not in kernels.KERNELS:
        raise UserError(f"unknown kernel '{config.kernel}' (choose from {', '.join(kernels.KERNELS)})")
    _, _, norm = kernels.kernel_shape(config.kernel)
    return {
        **fields.CONSTANTS,
        "DIM": config.dim,
        "DIM_REAL": float(config.dim),
        "PERIODIC_X": int(config.periodic[0]),
        "PERIODIC_Y": int(config.periodic[1]),
        "PERIODIC_Z": int(config.periodic[2]),
        "USE_VISCOSITY": bool(config.viscosity),
        "USE_BALSARA": bool(config.balsara and config.viscosity),
        "USE_CONDUCTION": bool(config.conduction),
        "USE_CONDUCTION_SWITCH": config.uses_conduction_switch,
        "USE_SIGNAL_VELOCITY": config.uses_signal_velocity,
        "USE_COOLING": config.cooling != "none",
        "USE_ALPHA_SWITCH": config.uses_alpha_switch,
        "USE_CULLEN_DEHNEN": config.uses_cullen_dehnen,
        "USE_VELOCITY_GRADIENT": config.uses_velocity_gradient,
        "USE_RECONSTRUCTION": config.uses_reconstruction,
        "USE_THERMAL_TIMESTEP": bool(config.thermal_timestep),
        "USE_ENERGY_FLOOR": bool(config.energy_floor),
        "USE_INDIVIDUAL_STEPS": bool(config.individual_steps),
        "USE_GRID_LEVELS": bool(config.grid_levels),
        "USE_GRAVITY": config.uses_gravity,
        "USE_TREE": config.uses_tree,
        "DISTRIBUTED": bool(config.distributed),
        "TREE_BITS": TREE_KEY_BITS // config.dim,
        "TREE_CELLS": 2 ** (TREE_KEY_BITS // config.dim),
        "TREE_SENTINEL": 2 ** TREE_KEY_BITS,
        "KERNEL_NORM": float(norm[config.dim]),
        "UNIT_BALL_VOLUME_D": float(kernels.UNIT_BALL_VOLUME[config.dim]),
    }


def reorder_item(config: KernelConfig) -> Callable:
    """The reorder loop body, generated from the fields carried under ``config`` (``grid_loops.reorder_source``)."""
    carried = fields.carried(config)
    item = codegen.exec_generated(grid_loops.reorder_source(carried), {}, "reorder")
    item = codegen.launch(item, when="global_steps")  # individual steps reorder field by field
    item.gpusph_arrays = ("order", *carried, *[f"{name}_out" for name in carried])
    return item


def reorder_one_items(config: KernelConfig) -> list[Callable]:
    """One reorder loop body per kind of carried array (``grid_loops.reorder_one_source``): the grid reorders
    field by field through one spare array per kind where memory counts (individual time steps)."""
    items = []
    for kind, name in reorder_templates(config).items():
        item = codegen.launch(codegen.exec_generated(grid_loops.reorder_one_source(name, kind), {}, f"reorder_{kind}"),
                              when="reorders_by_kind", images=True)
        item.gpusph_arrays = ("order", name, f"{name}_out")
        items.append(item)
    return items


def reorder_templates(config: KernelConfig) -> dict[str, str]:
    """The first carried field of each kind: its names stand for any array of the kind in ``reorder_<kind>``."""
    templates = {}
    for name in fields.carried(config):
        templates.setdefault(fields.FIELDS[name].kind, name)
    return templates


def argument_kinds() -> dict[str, str]:
    """The kind of every array a kernel may take: the fields, and the reorder's outputs."""
    kinds = fields.kinds()
    kinds.update({f"{name}_out": f.kind for name, f in fields.FIELDS.items() if f.size == fields.PER_PARTICLE})
    return kinds


def assemble(config: KernelConfig, primitives: dict, compile_function: Callable[[Callable, dict], Callable],
             module_name: str, walk: str = codegen.GRID_WALK,
             constant: Callable[[float], Any] = float) -> tuple[dict, list[Callable]]:
    """The namespace of one configuration, every shared function in it compiled by ``compile_function``, and
    the kernels' loop bodies (walks expanded) in definition order.

    ``constant`` converts float constants (Warp: to float64, so that they keep full precision)."""
    scheme = config.scheme
    modules = (*PHYSICS_MODULES, scheme, *SOURCE_MODULES, *(GRAVITY_MODULES if config.uses_gravity else ()),
               *(IMAGE_MODULES if config.images else ()))
    namespace = codegen.build_namespace(modules, {}, module_name)
    for name, value in list(namespace.items()):
        if type(value) is float:  # module-level float constants, at full precision
            namespace[name] = constant(value)
    namespace.update(primitives)
    for name, value in configuration_constants(config).items():
        namespace[name] = constant(value) if isinstance(value, float) else value
    missing = [name for name in codegen.VOCABULARY if name not in namespace]
    if missing:
        raise TypeError(f"the compiler binds no {', '.join(missing)}")
    compiled: dict[int, Callable] = {}
    items: list[Callable] = []

    def add(f: Callable) -> Callable:
        if id(f) not in compiled:
            source = codegen.expand_walks(f, walk, levels=config.grid_levels, skin=config.individual_steps)
            compiled[id(f)] = namespace[f.__name__] = compile_function(source, namespace)
            if getattr(f, "gpusph_launch", False):
                items.append(source)
        return compiled[id(f)]

    for f in codegen.shared_functions(modules):
        add(f)
    # the formulation's names, whichever shared function each is bound to (``energy_wbar`` takes some of its
    # pieces from ``common`` and ``energy_hbar``)
    for name, value in vars(scheme).items():
        if callable(value) and hasattr(value, "gpusph_kind"):
            namespace[name] = add(value)
    namespace["cooling_function"] = namespace[COOLING_FUNCTIONS.get(config.cooling, "cool_to_floor")]
    w_name, dw_name, _ = kernels.kernel_shape(config.kernel)
    namespace["kernel_w"] = namespace[w_name]
    namespace["kernel_dw"] = namespace[dw_name]
    add(reorder_item(config))
    for item in reorder_one_items(config):
        add(item)
    if config.walk_lanes:
        for item in lane_kernels():
            for part in lanes.lane_items(item):
                add(part)
    return namespace, items


def lane_kernels() -> list[Callable]:
    """The kernels also compiled with their walks dealt out to lanes (``lanes.lanes``)."""
    return [f for f in codegen.shared_functions(SOURCE_MODULES) if getattr(f, "gpusph_lanes", False)]


class Launches:
    """The compiled kernels of one configuration, launched by name: ``launches("force_pass", n)`` binds every
    array argument by its name from ``arrays`` (or from the keyword arguments given)."""

    def __init__(self, kernels: dict[str, tuple[Callable, tuple[str, ...]]], arrays: dict):
        self.kernels = kernels
        self.arrays = arrays
        self.bound: dict[str, tuple[Callable, tuple[str, ...]]] = {}  # name -> this caller's launch, arguments
        self.collected: list | None = None  # inside ``collecting``: the launches made, not yet run

    @contextlib.contextmanager
    def collecting(self, collect: bool = True):
        """Inside, every launch is collected instead of made, as (launch, n, arrays) in order, with the arrays
        bound when it was asked for: a sequence to hand to a backend's ``SequenceRunner`` (one CUDA graph).
        With ``collect`` off the launches are made as they are asked for and the sequence stays empty."""
        if not collect:
            yield []
            return
        if self.collected is not None:
            raise RuntimeError("launches are being collected already")
        self.collected = calls = []
        try:
            yield calls
        finally:
            self.collected = None

    def __call__(self, name: str, n: int, **given) -> None:
        bound = self.bound.get(name)
        if bound is None:
            compiled = self.kernels.get(name)
            if compiled is None:
                raise RuntimeError(f"kernel '{name}' is not compiled in this configuration (its launch's 'when')")
            kernel, arguments = compiled
            # a backend may replay a launch recorded for this caller (Warp: ``RecordedLaunch``)
            recorder = getattr(kernel, "recorder", None)
            bound = self.bound[name] = (recorder() if recorder else kernel), arguments
        launch, arguments = bound
        arrays = self.arrays
        bound_arrays = [given[a] if a in given else arrays[a] for a in arguments]
        if self.collected is not None:
            if n > 0:
                self.collected.append((launch, n, bound_arrays))
            return
        launch(n, *bound_arrays)

    def active(self, name: str, n_active: int, **given) -> None:
        """Launch ``name`` for the first ``n_active`` particles of the active list only (``codegen.active``)."""
        self(codegen.active_name(name), n_active, **given)


def compile_launches(backend, config: KernelConfig) -> dict[str, tuple[Callable, tuple[str, ...]]]:
    """The kernels of ``config`` on ``backend`` (compiled once per process and configuration): name ->
    (launch(n, *arrays), the array arguments in order)."""
    key = config.key()
    cache = backend.compiled
    if key not in cache:
        module_name = f"gpusph_{backend.precision}_{key}"
        backend.configure_module(module_name)
        namespace, items = assemble(config, backend.primitives(), backend.device_function, module_name,
                                    constant=backend.constant)
        kinds = argument_kinds()
        launches = {}
        eager = []  # the launches a step may make: compiled now
        for item in items:
            when = getattr(item, "gpusph_when", None)
            if when is not None and not getattr(config, when):
                continue  # never launched in this configuration: not compiled
            if config.images and not getattr(item, "gpusph_images", False):
                continue  # an image maker takes no step
            arguments = codegen.argument_names(item)[1:]
            names = [item.__name__]
            launches[item.__name__] = (backend.make_kernel(item, kinds, namespace), arguments)
            if config.launches_over_lists and getattr(item, "gpusph_active", False):
                names.append(codegen.active_name(item.__name__))
                launches[names[-1]] = (backend.make_kernel(item, kinds, namespace, over=codegen.ACTIVE_LIST),
                                       (codegen.ACTIVE_LIST, *arguments))
            if getattr(item, "gpusph_eager", True):
                eager += names
        stand_in = {kind: backend.array(kind, 1) for kind in set(kinds.values())}
        for name in eager:  # so that no first launch pauses a run to compile
            launch, arguments = launches[name]
            backend.compile_now(launch, [stand_in[kinds[a]] for a in arguments])
        cache[key] = launches
    return cache[key]
