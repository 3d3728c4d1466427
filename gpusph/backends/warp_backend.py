"""NVIDIA Warp backend: shared source compiled with ``wp.func``; kernels generated from the specs.

Warp's CPU backend runs a kernel on one thread; on CUDA one thread per particle.
"""


import itertools
import os
import typing
from typing import Any, Callable

import numpy as np

from ..errors import UserError
from ..source import codegen, fields
from .base import Backend, SequenceRunner, kernel_source


def _import_warp():
    import warp as wp

    wp.config.log_level = wp.LOG_WARNING
    wp.config.quiet = True
    wp.config.enable_backward = False  # no adjoints: halves compile time
    wp.init()
    return wp


class WarpBackend(Backend):
    name = "warp"

    def __init__(self, device: str = "cpu", precision: str = "f64"):
        super().__init__(device, precision)
        wp = self.wp = _import_warp()
        if device == "cuda" and not wp.is_cuda_available():
            raise UserError("--device cuda: Warp finds no CUDA device on this machine (use --device cpu)")
        self.wp_device = wp.get_device("cuda:0" if device == "cuda" else "cpu")
        self.real = wp.float64 if precision == "f64" else wp.float32
        self.vec = wp.vec3d if precision == "f64" else wp.vec3f
        self._types = {fields.REAL: self.real, fields.VEC: self.vec, fields.INT: wp.int32}
        # GPUSPH_WARP_LAUNCH=plain: every launch through wp.launch, which packs every argument anew
        self.recorded_launch = os.environ.get("GPUSPH_WARP_LAUNCH", "recorded") != "plain"
        # GPUSPH_WARP_GRAPH=on: a step's collected launches captured and replayed as CUDA graphs (off by
        # default: measured slower, see GraphRunner)
        self.graphs = device == "cuda" and os.environ.get("GPUSPH_WARP_GRAPH", "off") == "on"
        # GPUSPH_WARP_UPLOAD=pageable: small uploads to CUDA through a new pageable host array each time
        self.pinned_uploads = os.environ.get("GPUSPH_WARP_UPLOAD", "pinned") != "pageable"

    def primitives(self) -> dict[str, Any]:
        wp = self.wp

        @wp.func
        def atomic_inc(array: wp.array(dtype=wp.int32), index: int):
            return wp.atomic_add(array, index, 1)

        @wp.func
        def atomic_max(array: wp.array(dtype=wp.int32), index: int, value: int):
            wp.atomic_max(array, index, value)

        return {
            "COALESCED": self.device == "cuda",
            "real": self.real, "vec3": self.vec, "vec2i": wp.vec2i, "vec4i": wp.vec4i,
            "to_int": wp.int32, "sqrt": wp.sqrt, "pow": wp.pow, "exp": wp.exp,
            "floor": wp.floor, "fabs": wp.abs, "fmin": wp.min, "fmax": wp.max, "dot": wp.dot,
            "cross": wp.cross, "static": wp.static, "atomic_inc": atomic_inc, "atomic_max": atomic_max, "wp": wp,
            "A_real": wp.array(dtype=self.real), "A_vec": wp.array(dtype=self.vec),
            "A_int": wp.array(dtype=wp.int32), "A_n": wp.int32,
        }

    def constant(self, value: float) -> Any:
        return self.wp.float64(value)

    def configure_module(self, name: str) -> None:
        """Code-generation options of a configuration's module. Tuning knobs, all measured on an H100 (see
        the README): GPUSPH_WARP_FAST_MATH (default on for float32 on CUDA: approximate division and square
        root, as Taichi does by default) and GPUSPH_WARP_BLOCK_DIM (threads per block, default 256)."""
        default_fast = "1" if (self.device == "cuda" and self.precision == "f32") else "0"
        options = {"fast_math": os.environ.get("GPUSPH_WARP_FAST_MATH", default_fast) == "1",
                   "block_dim": int(os.environ.get("GPUSPH_WARP_BLOCK_DIM", "256"))}
        self.wp.set_module_options(options, module=name)

    def device_function(self, f: Callable, namespace: dict) -> Callable:
        annotations = {arg: typing.Any for arg in codegen.argument_names(f)}
        return self.wp.func(codegen.rebind(f, namespace, annotations), module=namespace["__name__"])

    def make_kernel(self, item: Callable, kinds: dict[str, str], namespace: dict, over: str | None = None) -> Callable:
        name = item.__name__ + ("_active_kernel" if over else "_kernel")
        source = kernel_source(item, kinds, "    {i} = wp.tid()\n", "    ", over=over, name=name)
        kernel = self.wp.kernel(codegen.exec_generated(source, namespace, name), module=namespace["__name__"])
        wp, device = self.wp, self.wp_device

        def launch(n: int, *arrays):
            if n > 0:
                wp.launch(kernel, dim=n, inputs=[n, *arrays], device=device)

        # each caller's own recorded launch (gpusph.configuration.Launches asks once per kernel and run)
        launch.recorder = lambda: RecordedLaunch(wp, kernel, device) if self.recorded_launch else launch
        return launch

    def array(self, kind: str, n: int) -> Any:
        return self.wp.zeros(max(n, 1), dtype=self._types[kind], device=self.wp_device)

    def from_numpy(self, kind: str, values: np.ndarray) -> Any:
        dtype = np.int32 if kind == fields.INT else self.np_real
        return self.wp.array(np.ascontiguousarray(values, dtype=dtype), dtype=self._types[kind], device=self.wp_device)

    def host_view(self, array: Any) -> np.ndarray | None:
        return array.numpy() if array.device.is_cpu else None  # a CPU array's numpy() shares its memory

    def to_numpy(self, array: Any) -> np.ndarray:
        return array.numpy().copy()

    def copy_into(self, target: Any, values: np.ndarray) -> None:
        dtype = np.int32 if target.dtype == self.wp.int32 else self.np_real
        if target.device.is_cpu:  # its numpy() is its memory, and a CPU launch has finished when it returns
            view = target.numpy()
            view[...] = np.asarray(values, dtype=dtype).reshape(view.shape)
            return
        if self.pinned_uploads and target.size <= PinnedUploads.LARGEST:
            uploads = getattr(target, "_gpusph_uploads", None)
            if uploads is None:
                uploads = target._gpusph_uploads = PinnedUploads(self.wp, target)
            uploads(target, np.asarray(values, dtype=dtype))
            return
        host = self.wp.array(np.ascontiguousarray(values, dtype=dtype), dtype=target.dtype, device="cpu")
        self.wp.copy(target, host)

    def synchronize(self) -> None:
        self.wp.synchronize_device(self.wp_device)

    def nbytes(self, array: Any) -> int:
        return int(array.capacity)

    def sequence_runner(self) -> SequenceRunner:
        return GraphRunner(self.wp, self.wp_device) if self.graphs else SequenceRunner()


class PinnedUploads:
    """The small host-to-device copies of one array (the parameter rows, several times a step) through a ring
    of pinned host buffers. A copy from pageable memory lets the driver make the host wait for the stream to
    reach it (it stages the data), a host round trip in the middle of a step's launches; one from pinned
    memory is queued like a launch. A buffer is written again only after its last copy has run (an event
    recorded behind it; with RING buffers and a step's few uploads the wait is almost never a wait)."""

    RING = 4
    LARGEST = 1 << 16  # elements: larger arrays (initial conditions, restores) go through pageable memory

    def __init__(self, wp, target):
        self.wp = wp
        self.buffers = [wp.empty(target.shape, dtype=target.dtype, device="cpu", pinned=True)
                        for _ in range(self.RING)]
        self.views = [buffer.numpy() for buffer in self.buffers]  # a CPU array's numpy() is its memory
        self.events = [None] * self.RING
        self.next = 0

    def __call__(self, target, values: np.ndarray) -> None:
        k = self.next
        self.next = (k + 1) % self.RING
        if self.events[k] is not None:
            self.wp.synchronize_event(self.events[k])
        self.views[k][...] = values.reshape(self.views[k].shape)
        self.wp.copy(target, self.buffers[k])
        self.events[k] = self.wp.get_stream(target.device).record_event()


class GraphRunner(SequenceRunner):
    """A caller's launch sequences, each captured once as a CUDA graph (``wp.capture_begin`` / ``capture_end``)
    and replayed with ``wp.capture_launch``: one host call for the whole sequence instead of one per kernel,
    and the GPU runs the kernels back to back. A graph holds its launches' sizes and arrays by value, so a
    sequence is replayed only where every launch, size and array is the one captured (the key); the carried
    arrays and their spares alternate at each grid build, so the sequences of a run alternate too, and the
    last ``GRAPHS`` are kept. The entries hold the sequences' arrays, so the ids in their keys stay theirs.

    Not the default: the step's host work (collecting its launches, the key) then all comes before the GPU
    starts, where launch by launch the GPU starts on the first kernel while the host issues the rest; measured
    slower (docs/results.md, "The global step without a host round trip")."""

    collects = True
    GRAPHS = 4

    def __init__(self, wp, device):
        self.wp, self.device = wp, device
        self.captured: dict[tuple, tuple] = {}  # key -> (graph, the calls it was captured from)
        self.captures = 0  # graphs captured so far

    def __call__(self, calls: list) -> None:
        key = tuple(itertools.chain.from_iterable((id(launch), n, *map(id, arrays)) for launch, n, arrays in calls))
        entry = self.captured.pop(key, None)
        if entry is None:
            if len(self.captured) >= self.GRAPHS:
                self.captured.pop(next(iter(self.captured)))
            self.wp.capture_begin(self.device)
            try:
                super().__call__(calls)
            finally:
                graph = self.wp.capture_end(self.device)
            entry = (graph, calls)
            self.captures += 1
        self.captured[key] = entry  # the most recent last: the oldest goes first
        self.wp.capture_launch(entry[0])


class RecordedLaunch:
    """One caller's launches of a kernel replayed from recorded ``wp.Launch`` commands (``wp.launch(...,
    record_cmd=True)``): ``wp.launch`` packs and checks all ~40 of a pass's arguments at every launch, which on a
    GPU sub-step of few active particles costs more host time than the kernel takes on the device. A command
    is kept for each of the last few sets of arrays the kernel was launched with (a grid build swaps the
    carried arrays with their spares, so the sets alternate), and a replay packs only n again where it
    changed; beyond ``SETS`` sets the oldest command is reused with the arrays that differ packed again. The
    commands hold the caller's arrays (``gpusph.configuration.Launches`` keeps one ``RecordedLaunch`` per
    kernel and run, so they go with the run)."""

    SETS = 4

    def __init__(self, wp, kernel, device):
        self.wp, self.kernel, self.device = wp, kernel, device
        self.commands: dict[tuple, list] = {}  # ids of the arrays -> [command, its n, the arrays]

    def __call__(self, n: int, *arrays) -> None:
        if n <= 0:
            return
        key = tuple(map(id, arrays))  # the entry holds the arrays: their ids stay theirs while it lives
        entry = self.commands.get(key)
        if entry is None:
            if len(self.commands) < self.SETS:
                command = self.wp.launch(self.kernel, dim=n, inputs=[n, *arrays], device=self.device,
                                         record_cmd=True)
                entry = [command, n, list(arrays)]
            else:
                entry = self.commands.pop(next(iter(self.commands)))
                command, held = entry[0], entry[2]
                for k, array in enumerate(arrays):
                    if array is not held[k]:
                        command.set_param_at_index(k + 1, array)
                        held[k] = array
            self.commands[key] = entry
        command = entry[0]
        if n != entry[1]:
            command.set_dim(n)
            command.set_param_at_index(0, n)
            entry[1] = n
        command.launch()
