"""Every physics test runs on both frameworks; CUDA cases run where a GPU is present and skip elsewhere.

GPUSPH_TEST_DEVICES (default "cpu,cuda") picks the devices to try.
"""

import functools
import os

import pytest

DEVICES = [d.strip() for d in os.environ.get("GPUSPH_TEST_DEVICES", "cpu,cuda").split(",") if d.strip()]
TARGETS = [(b, d) for d in DEVICES for b in ("warp", "taichi")]


@functools.lru_cache(maxsize=None)
def cuda_available() -> bool:
    try:
        import warp as wp

        wp.config.quiet = True
        return wp.is_cuda_available()
    except Exception:
        return False


def require_device(device: str) -> str:
    """``device``, or a clean skip where it is CUDA and there is no GPU."""
    if device == "cuda" and not cuda_available():
        pytest.skip("no CUDA device")
    return device


@pytest.fixture(params=TARGETS, ids=[f"{b}-{d}" for b, d in TARGETS])
def target(request):
    """(backend, device) for a test; CUDA targets skip cleanly without a GPU."""
    backend, device = request.param
    return backend, require_device(device)


@pytest.fixture(params=["warp", "taichi"])
def cpu_backend(request):
    return request.param
