"""Writing benchmark results: JSON, CSV and a printed table (all files written atomically)."""

from __future__ import annotations

import csv
import io
import json
import os
import platform

from ..io.diagnostics import atomic_write_text


def machine() -> dict:
    info = {"host": platform.node(), "processor": platform.processor() or platform.machine(),
            "cpus": os.cpu_count(), "python": platform.python_version()}
    try:
        import warp as wp

        info["warp"] = wp.__version__
        if wp.is_cuda_available():
            info["gpu"] = wp.get_device("cuda:0").name
    except Exception:  # pragma: no cover - reporting only
        pass
    try:
        import taichi as ti

        info["taichi"] = ".".join(map(str, ti.__version__))
    except Exception:  # pragma: no cover
        pass
    return info


def flatten(record: dict, prefix: str = "") -> dict:
    flat = {}
    for key, value in record.items():
        if isinstance(value, dict):
            flat.update(flatten(value, f"{prefix}{key}."))
        else:
            flat[f"{prefix}{key}"] = value
    return flat


def write_results(out: str, name: str, records: list[dict]) -> tuple[str, str]:
    os.makedirs(out, exist_ok=True)
    json_path = os.path.join(out, f"{name}.json")
    atomic_write_text(json_path, json.dumps({"machine": machine(), "results": records}, indent=2, default=float))
    rows = [flatten(r) for r in records]
    columns = sorted({k for row in rows for k in row}, key=lambda k: (k.count("."), k))
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=columns, lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows)
    csv_path = os.path.join(out, f"{name}.csv")
    atomic_write_text(csv_path, buffer.getvalue())
    return json_path, csv_path


def table(records: list[dict], columns: list[tuple[str, str, str]]) -> str:
    """A markdown table: columns are (header, key, format)."""
    lines = ["| " + " | ".join(h for h, _, _ in columns) + " |", "|" + "---|" * len(columns)]
    for record in records:
        flat = flatten(record)
        cells = []
        for _, key, fmt in columns:
            value = flat.get(key, "")
            cells.append(format(value, fmt) if isinstance(value, (int, float)) and fmt else str(value))
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)
