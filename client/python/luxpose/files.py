"""The input files an operator uploads, read as luxposectl reads them (formats/).

- A run CSV (data/acteck_cw760.csv): a header naming the columns in any order,
  true_x_mm, true_y_mm, true_z_mm, measured_x_mm, measured_y_mm, measured_z_mm, lux and
  an optional stop; comma-separated, no quoting, blank lines skipped, CRLF and a UTF-8
  BOM accepted. An unknown column is an error: a typo must not drop a column.
- A frame run: DIR/manifest.csv with file, true_x_mm, true_y_mm, true_z_mm, lux and an
  optional stop. Rows sharing a stop are that stop's frames, in file order, and must
  agree on truth and lux; a row without a stop is a stop of its own.

Errors are ValueError naming the file, the line and the column. Pure functions;
thread-safe.
"""

import os
from dataclasses import dataclass
from typing import Dict, List, Optional

RUN_COLUMNS = ("true_x_mm", "true_y_mm", "true_z_mm", "measured_x_mm", "measured_y_mm",
               "measured_z_mm", "lux")
MANIFEST_COLUMNS = ("file", "true_x_mm", "true_y_mm", "true_z_mm", "lux")


def _cells(line):
    return [c.strip(" \t\r") for c in line.split(",")]


def read_table(path, required, optional=("stop",)):
    """[(line number, {column: cell})] of a CSV with a naming header."""
    with open(path, encoding="utf-8-sig", newline="") as f:
        lines = f.read().split("\n")
    if not lines or not lines[0].strip():
        raise ValueError(f"{path}: CSV is empty; expected a header line")
    header = _cells(lines[0])
    accepted = list(required) + list(optional)
    for i, name in enumerate(header):
        if name not in accepted:
            raise ValueError(f"{path}: line 1: unknown column '{name}'; accepted: "
                             + ", ".join(accepted))
        if name in header[:i]:
            raise ValueError(f"{path}: line 1: column '{name}' appears twice")
    for name in required:
        if name not in header:
            raise ValueError(f"{path}: line 1: required column '{name}' is missing")
    rows = []
    for number, line in enumerate(lines[1:], start=2):
        if not line.strip(" \t\r"):
            continue
        cells = _cells(line)
        if len(cells) != len(header):
            raise ValueError(f"{path}: line {number}: {len(cells)} cells, the header "
                             f"has {len(header)}")
        rows.append((number, dict(zip(header, cells))))
    return rows


def _float(path, number, row, column):
    try:
        return float(row[column])
    except ValueError:
        raise ValueError(f"{path}: line {number}, column '{column}': "
                         f"'{row[column][:32]}' is not a number") from None


def _stop(path, number, row):
    cell = row.get("stop", "")
    if cell == "":
        return None
    try:
        return int(cell)
    except ValueError:
        raise ValueError(f"{path}: line {number}, column 'stop': '{cell[:32]}' is not "
                         "a whole number") from None


def read_run_csv(path) -> List[Dict[str, float]]:
    """The samples of a run CSV: dicts of the seven columns as floats, and "stop" (an
    int) where given."""
    samples = []
    for number, row in read_table(path, RUN_COLUMNS):
        sample = {c: _float(path, number, row, c) for c in RUN_COLUMNS}
        stop = _stop(path, number, row)
        if stop is not None:
            sample["stop"] = stop
        samples.append(sample)
    return samples


@dataclass
class FrameStop:
    """One stop of a frame run: its truth and lux, and its frames' paths."""
    true_x_mm: float
    true_y_mm: float
    true_z_mm: float
    lux: float
    stop: Optional[int]
    files: List[str]
    line: int

    @property
    def source(self):
        """Sample.source as luxposectl sends it: "f.png" or "f.png and 5 more"."""
        first = os.path.basename(self.files[0])
        return first if len(self.files) == 1 else f"{first} and {len(self.files) - 1} more"


def read_frame_manifest(folder) -> List[FrameStop]:
    """The stops of FOLDER/manifest.csv, in the order their first frame appears."""
    path = os.path.join(folder, "manifest.csv")
    stops, by_stop = [], {}
    for number, row in read_table(path, MANIFEST_COLUMNS):
        truth = tuple(_float(path, number, row, c) for c in MANIFEST_COLUMNS[1:])
        stop = _stop(path, number, row)
        if not row["file"]:
            raise ValueError(f"{path}: line {number}: 'file' is empty")
        frame = os.path.join(folder, row["file"])
        known = by_stop.get(stop) if stop is not None else None
        if known is None:
            stops.append(FrameStop(*truth, stop=stop, files=[frame], line=number))
            if stop is not None:
                by_stop[stop] = stops[-1]
            continue
        if (known.true_x_mm, known.true_y_mm, known.true_z_mm, known.lux) != truth:
            raise ValueError(f"{path}: line {number}: stop {stop} has other ground truth "
                             f"or lux than on line {known.line}")
        known.files.append(frame)
    return stops
