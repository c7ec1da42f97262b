"""Writing output files atomically: a temporary file in the target folder, then a rename."""

from __future__ import annotations

import json
import os
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np

from spacearm_cli.core.trajectory import Trajectory
from spacearm_cli.errors import OutputError


@contextmanager
def replaced_atomically(path: Path) -> Iterator[str]:
    """Yield a temporary file's name in `path`'s folder; on success it is renamed onto `path`, so no half
    file is ever left. It gets the permissions a plain open() would (mkstemp's are 0600). Errors of the
    file system become `OutputError` (exit code 2)."""
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
        os.close(fd)
        mask = os.umask(0)
        os.umask(mask)
        os.chmod(tmp, 0o666 & ~mask)
    except OSError as exc:
        raise OutputError(path, exc.strerror or str(exc)) from None
    try:
        yield tmp
        os.replace(tmp, path)
    except OSError as exc:
        raise OutputError(path, exc.strerror or str(exc)) from None
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def write_text_atomic(path: Path, text: str) -> None:
    """Write `text` to `path` atomically (see `replaced_atomically`)."""
    with replaced_atomically(path) as tmp, open(tmp, "w", encoding="utf-8") as fh:
        fh.write(text)


def write_json_atomic(path: Path, data: Any) -> None:
    """Write `data` as JSON atomically (see `replaced_atomically`)."""
    write_text_atomic(path, json.dumps(data, indent=1, allow_nan=False) + "\n")


def write_trajectory_csv(path: Path, traj: Trajectory) -> None:
    """trajectory.csv: time [s], then per joint position [deg], velocity [deg/s], acceleration [deg/s²]."""
    n = traj.q.shape[1]
    header = ["t_s"]
    header += [f"q{j + 1}_deg" for j in range(n)]
    header += [f"qd{j + 1}_deg_s" for j in range(n)]
    header += [f"qdd{j + 1}_deg_s2" for j in range(n)]
    data = (
        np.column_stack([traj.t, np.degrees(traj.q), np.degrees(traj.qd), np.degrees(traj.qdd)]) + 0.0
    )  # no "-0"
    with replaced_atomically(path) as tmp, open(tmp, "w", encoding="utf-8") as fh:
        np.savetxt(fh, data, delimiter=",", header=",".join(header), comments="", fmt="%.10g")


def write_jsonl_atomic(path: Path, records: list[dict[str, Any]]) -> None:
    """Write one JSON object per line, atomically (see `replaced_atomically`)."""
    write_text_atomic(path, "".join(json.dumps(record, allow_nan=False) + "\n" for record in records))


def write_crash_log(exc: BaseException, context: str = "") -> str:
    """Write `exc`'s traceback, the command line, `context` and the version to a new file in the
    temporary folder (SPACEARM_LOG_DIR overrides it); its path, or a note when even that failed. For
    errors nothing foresaw (bugs): the user sees one line naming the file."""
    import datetime as dt
    import sys
    import traceback

    from spacearm_cli.version import __version__

    folder = os.environ.get("SPACEARM_LOG_DIR") or tempfile.gettempdir()
    stamp = dt.datetime.now().strftime("%Y%m%d-%H%M%S")
    try:
        fd, name = tempfile.mkstemp(prefix=f"spacearm-crash-{stamp}-", suffix=".log", dir=folder)
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            fh.write(f"spacearm {__version__}, Python {sys.version.split()[0]}\n")
            fh.write("command: " + " ".join(sys.argv) + "\n")
            fh.write(f"{context}\n\n" if context else "\n")
            fh.write("".join(traceback.format_exception(exc)))
    except OSError as err:
        return f"(no log: cannot write to {folder}: {err.strerror or err})"
    return name
