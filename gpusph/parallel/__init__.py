"""Runs over several processes through MPI (mpi4py): one rank per GPU or CPU socket.

``mpiexec -n R gpusph run SCENE ...`` runs R ranks; each evolves the particles of its part of the box
(``decomposition``) with halo copies of its neighbours' particles (``simulation.DistributedSimulation``). A
process not started by an MPI launcher never imports mpi4py and runs as a single process.
"""

from __future__ import annotations

import os
import shutil
import subprocess

from ..errors import UserError

# what the MPI launchers (MPICH's hydra, Open MPI, PMIx, Slurm's srun) put in each rank's environment
LAUNCHER_VARIABLES = ("PMI_SIZE", "PMI_RANK", "OMPI_COMM_WORLD_SIZE", "PMIX_RANK")
LOCAL_RANK_VARIABLES = ("MPI_LOCALRANKID", "OMPI_COMM_WORLD_LOCAL_RANK", "SLURM_LOCALID", "PMI_LOCAL_RANK")


def launched() -> bool:
    """Whether this process was started by an MPI launcher."""
    return any(name in os.environ for name in LAUNCHER_VARIABLES)


def world():
    """MPI's world communicator where this process was started by an MPI launcher, else None (mpi4py is then
    not imported)."""
    if not launched():
        return None
    try:
        from mpi4py import MPI
    except ImportError:
        raise UserError("started by an MPI launcher, but mpi4py is not installed (pip install 'gpusph[mpi]')") from None
    return MPI.COMM_WORLD


RANK_VARIABLES = ("PMI_RANK", "OMPI_COMM_WORLD_RANK", "PMIX_RANK")


def _first_set(names) -> int:
    """The first of these launcher variables that is set (0 where none is)."""
    return next((int(os.environ[name]) for name in names if name in os.environ), 0)


def launcher_rank() -> int:
    """This process's rank as its MPI launcher gave it (0 outside MPI), without starting MPI."""
    return _first_set(RANK_VARIABLES)


def local_rank() -> int:
    """This process's rank among the ranks of its node."""
    return _first_set(LOCAL_RANK_VARIABLES)


def pick_local_gpu(device: str | None) -> None:
    """With ``--device cuda``, each rank of a node takes its own GPU (round robin where there are more ranks
    than GPUs, which then share), by CUDA_VISIBLE_DEVICES before a framework starts CUDA; a device the user
    named (cuda:1) or CUDA_VISIBLE_DEVICES already set are left as they are."""
    if device != "cuda" or "CUDA_VISIBLE_DEVICES" in os.environ or shutil.which("nvidia-smi") is None:
        return
    try:
        listed = subprocess.run(["nvidia-smi", "-L"], capture_output=True, text=True, timeout=30).stdout
    except (OSError, subprocess.SubprocessError):
        return
    gpus = sum(1 for line in listed.splitlines() if line.startswith("GPU "))
    if gpus > 0:
        os.environ["CUDA_VISIBLE_DEVICES"] = str(local_rank() % gpus)


def any_op():
    """MPI's logical or (for ``comm.allreduce``)."""
    from mpi4py import MPI

    return MPI.LOR


def rank() -> int:
    """This process's rank in a distributed run (0 in one process)."""
    comm = world()
    return 0 if comm is None else comm.Get_rank()
