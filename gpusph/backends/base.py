"""The backend interface: what the step loop (``gpusph.simulation``) needs from a compute framework.

A backend owns device memory and compiled kernels. It knows nothing of physics: the kernels come from the
shared source (``gpusph.physics``, ``gpusph.backends.loops``), compiled for one :class:`KernelConfig` by
:meth:`Backend.compile`, which binds the configuration's compile-time constants and the framework's
primitives into one namespace (see ``gpusph.backends.codegen``).
"""

from __future__ import annotations

import hashlib
from dataclasses import astuple, dataclass
from typing import Any, Callable

import numpy as np

from .. import physics
from ..errors import UserError
from ..physics import cooling, formulations, kernels
from . import codegen, loops

BACKENDS = ("taichi", "warp")
DEVICES = ("cpu", "cuda")
PRECISIONS = ("f32", "f64")


@dataclass(frozen=True)
class KernelConfig:
    """Everything that changes the generated code. Floats that only change values (gamma, alpha, ...)
    are run-time parameters, so changing them does not recompile."""

    dim: int
    periodic: tuple[bool, bool, bool]
    kernel: str = "cubic"
    viscosity: bool = True
    balsara: bool = False
    formulation: str = "entropy"
    conduction: bool = False
    cooling: str = "none"
    alpha_switch: bool = False
    reconstruction: bool = False

    @property
    def uses_reconstruction(self) -> bool:
        """The viscosity's reconstruction only acts where there is a viscosity to give the jump to."""
        return bool(self.reconstruction and self.viscosity)

    def key(self) -> str:
        return hashlib.sha1(repr(astuple(self)).encode()).hexdigest()[:12]


# kernel name -> (shape w(u), its derivative w'(u), normalisation per dimension)
KERNEL_SHAPES = {
    "cubic": ("cubic_spline_w", "cubic_spline_dw", kernels.CUBIC_SPLINE_NORM),
    "quartic": ("quartic_spline_w", "quartic_spline_dw", kernels.kernel_norms("quartic")),
    "quintic": ("quintic_spline_w", "quintic_spline_dw", kernels.kernel_norms("quintic")),
    "wendland_c2": ("wendland_c2_w", "wendland_c2_dw", kernels.kernel_norms("wendland_c2")),
    "wendland_c4": ("wendland_c4_w", "wendland_c4_dw", kernels.kernel_norms("wendland_c4")),
    "wendland_c6": ("wendland_c6_w", "wendland_c6_dw", kernels.kernel_norms("wendland_c6")),
}

SHARED_MODULES = (*physics.PHYSICS_MODULES, loops)


def configuration_constants(config: KernelConfig) -> dict[str, Any]:
    """Compile-time names of a configuration (floats are given in float64; the source casts with real())."""
    if config.kernel not in KERNEL_SHAPES:
        raise UserError(f"unknown kernel '{config.kernel}' (choose from {', '.join(KERNEL_SHAPES)})")
    _, _, norm = KERNEL_SHAPES[config.kernel]
    return {
        "DIM": config.dim,
        "DIM_REAL": float(config.dim),
        "PERIODIC_X": int(config.periodic[0]),
        "PERIODIC_Y": int(config.periodic[1]),
        "PERIODIC_Z": int(config.periodic[2]),
        "USE_VISCOSITY": bool(config.viscosity),
        "USE_BALSARA": bool(config.balsara and config.viscosity),
        "USE_CONDUCTION": bool(config.conduction),
        "USE_COOLING": config.cooling != "none",
        "USE_ALPHA_SWITCH": bool(config.alpha_switch and config.viscosity),
        "USE_RECONSTRUCTION": config.uses_reconstruction,
        "FORMULATION": formulations.FORMULATIONS.index(config.formulation),
        "KERNEL_NORM": float(norm[config.dim]),
        "UNIT_BALL_VOLUME_D": float(kernels.UNIT_BALL_VOLUME[config.dim]),
    }


class Backend:
    """Device memory, kernel compilation and launches of one framework on one device."""

    name: str = "?"

    def __init__(self, device: str, precision: str):
        if device not in DEVICES:
            raise UserError(f"unknown device '{device}' (choose from {', '.join(DEVICES)})")
        if precision not in PRECISIONS:
            raise UserError(f"unknown precision '{precision}' (choose from {', '.join(PRECISIONS)})")
        self.device = device
        self.precision = precision
        self.np_real = np.float64 if precision == "f64" else np.float32
        self._compiled: dict[str, dict[str, Callable]] = {}

    # ---- what a framework provides ----
    def primitives(self) -> dict[str, Any]:
        """The shared-source vocabulary bound to this framework (real, vec3, sqrt, static, ...)."""
        raise NotImplementedError

    def device_function(self, f: Callable, namespace: dict) -> Callable:
        raise NotImplementedError

    def make_kernel(self, spec: codegen.KernelSpec, namespace: dict) -> Callable:
        """A callable launch(n, *arrays) for spec."""
        raise NotImplementedError

    def configure_module(self, name: str) -> None:
        """Framework options for the compiled module of one configuration (none by default)."""

    def constant(self, value: float) -> Any:
        """A float compile-time constant as the framework reads it at full (float64) precision."""
        return value

    def array(self, kind: str, n: int) -> Any:
        """A zeroed device array of n reals, vec3s or int32s."""
        raise NotImplementedError

    def from_numpy(self, kind: str, values: np.ndarray) -> Any:
        raise NotImplementedError

    def to_numpy(self, array: Any) -> np.ndarray:
        raise NotImplementedError

    def copy_into(self, target: Any, values: np.ndarray) -> None:
        """Overwrite a device array with host values of the same length."""
        raise NotImplementedError

    def synchronize(self) -> None:
        pass

    # ---- shared machinery ----
    def compile(self, config: KernelConfig) -> dict[str, Callable]:
        """Kernels for ``config``, compiled once per process and configuration."""
        key = config.key()
        if key not in self._compiled:
            constants = configuration_constants(config)
            for name, value in list(constants.items()):
                if isinstance(value, float):
                    constants[name] = self.constant(value)
            namespace = codegen.build_namespace(SHARED_MODULES, {}, f"gpusph_{self.precision}_{key}")
            self.configure_module(namespace["__name__"])
            for name, value in list(namespace.items()):
                if type(value) is float:  # module-level float constants, at full precision
                    namespace[name] = self.constant(value)
            namespace.update(self.primitives())
            namespace.update(constants)
            for f in codegen.shared_functions(SHARED_MODULES):
                namespace[f.__name__] = self.device_function(f, namespace)
            namespace["cooling_function"] = namespace[cooling.COOLING_FUNCTIONS.get(config.cooling, "cool_to_floor")]
            w_name, dw_name, _ = KERNEL_SHAPES[config.kernel]
            namespace["kernel_w"] = namespace[w_name]
            namespace["kernel_dw"] = namespace[dw_name]
            self._compiled[key] = {spec.name: self.make_kernel(spec, namespace) for spec in loops.KERNELS}
        return self._compiled[key]
