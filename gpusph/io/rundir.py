"""A run's output directory (``--out``): checked and locked before the run, the earlier run's own files
replaced only once this run has started.

A directory is used only if it is new, empty, or holds an earlier gpusph run (its ``gpusph_run.json``): nothing
a user wrote there is touched, and of an earlier run only its own snapshots (``snapshot_NNNN.hdf5``) are
removed, after this run's backend is built, so a run that fails to start loses nothing. One run at a time: a
lock file holding the writer's process id; a second run into the same directory is refused while that process
lives (a lock left by a killed run is taken over, and the temporary files that run left are removed).
"""

from __future__ import annotations

import os

from ..errors import UserError
from .checkpoint import CHECKPOINT_NAME
from .diagnostics import TEMPORARY_NAME
from .snapshot import SNAPSHOT_NAME

MARKER = "gpusph_run.json"
STOP_FILE = "STOP"  # a file of this name in the directory stops the run at the end of its step (resumable)
LOCK = ".gpusph.lock"


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # a process of another user
        return True
    return True


class RunDirectory:
    """``with RunDirectory(out) as directory:`` holds the lock for the run; ``clear_earlier()`` once it has
    started."""

    def __init__(self, path: str):
        self.path = path
        self.lock = os.path.join(path, LOCK)
        self.held = False

    def __enter__(self) -> "RunDirectory":
        self.claim()
        return self

    def __exit__(self, *exc) -> None:
        self.release()

    def claim(self) -> None:
        out = self.path
        if os.path.exists(out) and not os.path.isdir(out):
            raise UserError(f"--out {out}: exists and is not a directory")
        try:
            os.makedirs(out, exist_ok=True)
        except OSError as error:
            raise UserError(f"--out {out}: cannot create it ({error.strerror})") from None
        entries = [e for e in os.listdir(out) if not e.startswith(".") and e != STOP_FILE]
        if entries and MARKER not in entries:
            raise UserError(f"--out {out}: directory is not empty and holds no earlier gpusph run; "
                            "choose another --out")
        for _ in range(2):  # a second try after removing a dead run's lock
            try:
                handle = os.open(self.lock, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
            except FileExistsError:
                owner = self._owner()
                if owner is not None and _alive(owner):
                    raise UserError(f"--out {out}: another gpusph run (process {owner}) is writing there; "
                                    "wait for it or choose another --out") from None
                os.remove(self.lock)
                continue
            with os.fdopen(handle, "w") as f:
                f.write(str(os.getpid()))
            self.held = True
            self._remove_dead_temporaries()
            return
        raise UserError(f"--out {out}: cannot take its lock file {LOCK}")

    def _owner(self) -> int | None:
        try:
            with open(self.lock) as f:
                return int(f.read().strip() or "0") or None
        except (OSError, ValueError):
            return None

    def _remove_dead_temporaries(self) -> None:
        """Half-written files of a run that was killed (a live writer's are left alone)."""
        for name in os.listdir(self.path):
            match = TEMPORARY_NAME.fullmatch(name)
            if match and not _alive(int(match.group(1))):
                os.remove(os.path.join(self.path, name))

    def clear_earlier(self) -> None:
        """Remove the earlier run's snapshots and checkpoint (this run writes its own), no other file."""
        for name in os.listdir(self.path):
            if SNAPSHOT_NAME.fullmatch(name) or name == CHECKPOINT_NAME:
                os.remove(os.path.join(self.path, name))

    def release(self) -> None:
        if self.held and self._owner() == os.getpid():
            os.remove(self.lock)
        self.held = False
