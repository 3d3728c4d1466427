"""The run log: one CSV row of conserved quantities per step, rewritten atomically."""

from __future__ import annotations

import contextlib
import csv
import io
import json
import os
import re

COLUMNS = ("step", "time", "dt", "E_kin", "E_int", "E_tot", "px", "py", "pz", "mass", "h_max", "active", "E_pot")


# atomic_path's temporary names: hidden, the writer's process id in them (a killed writer's can be told apart)
TEMPORARY_NAME = re.compile(r"\..+\.tmp-(\d+)(\.[^.]+)?")


@contextlib.contextmanager
def atomic_path(path: str):
    """Yield a temporary name beside ``path`` to write to (same extension, so writers that pick a format or
    append a suffix by name behave as for ``path``); on success its bytes are made durable and it is moved
    onto ``path``, on failure it is removed. A reader sees the old file or the new one, never a part."""
    directory, name = os.path.split(os.path.abspath(path))
    stem, extension = os.path.splitext(name)
    tmp = os.path.join(directory, f".{stem}.tmp-{os.getpid()}{extension}")
    try:
        yield tmp
        with open(tmp, "rb") as handle:
            os.fsync(handle.fileno())
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.remove(tmp)
        raise


def atomic_write_text(path: str, text: str) -> None:
    """Write a text file so that a reader sees the old content or the new one, never a part."""
    with atomic_path(path) as tmp:
        with open(tmp, "w", newline="") as handle:
            handle.write(text)


def write_diagnostics(path: str, rows: list[dict]) -> None:
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=COLUMNS, extrasaction="ignore", lineterminator="\n")
    writer.writeheader()
    for row in rows:
        writer.writerow({k: (repr(v) if isinstance(v, float) else v) for k, v in row.items()})
    atomic_write_text(path, buffer.getvalue())


def read_diagnostics(path: str) -> dict:
    """Columns of a diagnostics file as lists of floats."""
    with open(path, newline="") as handle:
        rows = list(csv.DictReader(handle))
    return {key: [float(row[key]) for row in rows] for key in (rows[0].keys() if rows else COLUMNS)}


def read_diagnostic_rows(path: str) -> list[dict]:
    """The rows of a diagnostics file as ``write_diagnostics`` took them (floats to the bit: they are written
    with repr; ``step`` and ``active`` as ints)."""
    with open(path, newline="") as handle:
        return [{key: (int(value) if key in ("step", "active") else float(value)) for key, value in row.items()}
                for row in csv.DictReader(handle)]


def write_json(path: str, data: dict) -> None:
    atomic_write_text(path, json.dumps(data, indent=2, sort_keys=True) + "\n")
