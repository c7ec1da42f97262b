"""Writing outputs atomically: each file as a temporary file in its folder, then a rename; a plan's set
of files as a staged folder that replaces the output folder in one step (`replaced_folder`)."""

from __future__ import annotations

import ctypes
import errno
import json
import os
import shutil
import stat
import sys
import tempfile
from collections.abc import Collection, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from spacearm_cli.errors import OutputError

if TYPE_CHECKING:
    from spacearm_cli.core.trajectory import Trajectory


def output_target(path: Path) -> tuple[Path, bool]:
    """Where a file written to `path` goes, and whether it is written through rather than replaced.

    Every file spacearm writes follows this one rule: nothing there or a regular file is replaced
    atomically (`replaced_atomically`); a symbolic link is followed and its final target written by the
    same rule, so the link stays; a character device or a FIFO (``/dev/stdout``, ``/dev/null``, a pipe)
    is written through and stays what it is; anything else (a folder, a block device, a socket, a link
    loop) is an `OutputError` and nothing is written.
    """
    target = Path(os.path.realpath(path)) if path.is_symlink() else path
    try:
        mode = os.stat(target).st_mode
    except FileNotFoundError:
        return target, False
    except OSError as exc:
        raise OutputError(path, exc.strerror or str(exc)) from None
    if stat.S_ISREG(mode):
        return target, False
    if stat.S_ISCHR(mode) or stat.S_ISFIFO(mode):
        return target, True
    if stat.S_ISDIR(mode):
        raise OutputError(path, "is a folder; expected a file name")
    kind = "a block device" if stat.S_ISBLK(mode) else "a socket" if stat.S_ISSOCK(mode) else "not a file"
    raise OutputError(path, f"is {kind}, not a regular file: refusing to replace it")


@contextmanager
def replaced_atomically(path: Path) -> Iterator[str]:
    """Yield the name to write `path`'s content to: a temporary file in the folder of `path` (a
    symlink's target), renamed onto it on success, so no half file is ever left; or, for a character
    device or a FIFO, the node itself, written through (`output_target`). A new file gets the
    permissions a plain open() would (mkstemp's are 0600). Errors of the file system become
    `OutputError` (exit code 2)."""
    target, through = output_target(path)
    if through:
        try:
            yield str(target)
        except OSError as exc:
            raise OutputError(path, exc.strerror or str(exc)) from None
        return
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=target.parent)
        os.close(fd)
        mask = os.umask(0)
        os.umask(mask)
        os.chmod(tmp, 0o666 & ~mask)
    except OSError as exc:
        raise OutputError(path, exc.strerror or str(exc)) from None
    try:
        yield tmp
        os.replace(tmp, target)
    except OSError as exc:
        raise OutputError(path, exc.strerror or str(exc)) from None
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


@contextmanager
def replaced_folder(out_dir: Path, owned: Collection[str]) -> Iterator[Path]:
    """Yield an empty staging folder beside `out_dir`; when the block succeeds, its files become
    `out_dir`'s, and the files named in `owned` that it lacks are gone.

    When `out_dir` holds only `owned` files (or does not exist) the two folders are swapped in one
    rename (Linux `renameat2(RENAME_EXCHANGE)`), so a process killed at any moment leaves either the
    previous complete set or the new one. A folder holding other files too keeps them: the files are
    then moved in one by one, `path.json` (when owned) removed first and written last, so a complete
    path.json always belongs to the files beside it. A staging folder left by a killed process is
    removed by the next call.
    """
    target = out_dir.resolve() if out_dir.is_symlink() else out_dir
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        _remove_orphans(target)
        stage = Path(tempfile.mkdtemp(prefix=f".{target.name}.partial-{os.getpid()}-", dir=target.parent))
    except OSError as exc:
        raise OutputError(out_dir, exc.strerror or str(exc)) from None
    try:
        yield stage
        _commit(stage, target, owned)
    except OSError as exc:
        raise OutputError(out_dir, exc.strerror or str(exc)) from None
    finally:
        shutil.rmtree(stage, ignore_errors=True)


def _remove_orphans(target: Path) -> None:
    """Remove the staging folders of `target` whose process has ended (killed mid-write)."""
    for folder in target.parent.glob(f".{target.name}.partial-*-*"):
        try:
            pid = int(folder.name[len(target.name) + 10 :].split("-")[0])
            os.kill(pid, 0)
        except ProcessLookupError:
            shutil.rmtree(folder, ignore_errors=True)
        except (ValueError, PermissionError):  # not ours, or another user's live process
            continue


def _owned(name: str, owned: Collection[str]) -> bool:
    """An output file, or the temporary file of one that a killed write left (`replaced_atomically`)."""
    return name in owned or any(name.startswith(f".{o}.") and name.endswith(".tmp") for o in owned)


def _commit(stage: Path, target: Path, owned: Collection[str]) -> None:
    """Make `stage`'s files `target`'s (see `replaced_folder`)."""
    mask = os.umask(0)
    os.umask(mask)
    if not target.exists():
        os.chmod(stage, 0o777 & ~mask)  # mkdtemp's folder is 0700
        os.rename(stage, target)
        return
    if not target.is_dir():
        raise NotADirectoryError(errno.ENOTDIR, "is a file, not a folder")
    if all(_owned(p.name, owned) and not p.is_dir() for p in target.iterdir()):
        os.chmod(stage, target.stat().st_mode & 0o7777)
        if _exchange(stage, target):
            return  # stage now holds the previous outputs, removed by the caller
    new = sorted(stage.iterdir(), key=lambda p: p.name == "path.json")  # path.json last
    (target / "path.json").unlink(missing_ok=True)
    for name in owned:
        if not (stage / name).exists():
            (target / name).unlink(missing_ok=True)
    for path in new:
        _move(path, target / path.name)


def _exchange(a: Path, b: Path) -> bool:
    """Swap two folders in one step; False where the system or the file system cannot."""
    if not sys.platform.startswith("linux"):
        return False
    renameat2 = getattr(ctypes.CDLL(None, use_errno=True), "renameat2", None)
    if renameat2 is None:  # glibc < 2.28, musl
        return False
    at_fdcwd, rename_exchange = -100, 2
    return renameat2(at_fdcwd, os.fsencode(a), at_fdcwd, os.fsencode(b), rename_exchange) == 0


def _move(src: Path, dst: Path) -> None:
    """Rename `src` onto `dst`, or copy it beside `dst` and rename that when they are on two file
    systems (a staging folder outside a mount point)."""
    try:
        os.replace(src, dst)
    except OSError as exc:
        if exc.errno != errno.EXDEV:
            raise
        with replaced_atomically(dst) as tmp:
            shutil.copyfile(src, tmp)


def check_output_path(path: Path, folder: bool = False) -> None:
    """An `OutputError` now, before any work, when `path` could not be written later: a file where a
    folder must be (an ancestor, or `path` itself with `folder`), or where a file goes something
    `output_target` refuses."""
    if folder and path.exists() and not path.is_dir():
        raise OutputError(path, "is a file, not a folder" if path.is_file() else "is not a folder")
    parent = path.parent
    while not parent.exists() and parent != parent.parent:
        parent = parent.parent
    if parent.exists() and not parent.is_dir():
        raise OutputError(path, f"{parent} is a file, not a folder")
    if not folder:
        output_target(path)  # a folder, a block device or a socket: refused now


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
