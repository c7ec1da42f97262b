"""No command turns a path that is not a regular file into one.

Every writer shares one rule (`report.files.output_target`): nothing there or a regular file is
replaced atomically; a symbolic link keeps being a link and its target is written; a character device
or a FIFO is written through and stays what it is; a folder, a block device or a socket is refused in
one line (exit 2) and left alone. Checked for the rule itself and through each command that writes a
named file: `show --out`, `view --out`, `export-urdf --out`, `batch --junit` and `--ompl-log`.
"""

from __future__ import annotations

import os
import socket
import stat
import threading
from collections.abc import Callable, Iterator
from pathlib import Path

import pytest
from typer.testing import CliRunner

from spacearm_cli.cli import app
from spacearm_cli.errors import OutputError
from spacearm_cli.report.files import output_target, write_text_atomic

ROOT = Path(__file__).resolve().parent.parent
CASE2 = ROOT / "scenarios" / "xie2020_case2.yaml"


def _char_device(folder: Path) -> Path:
    """A character device like /dev/null (made with mknod where this user may), else /dev/null."""
    node = folder / "null"
    try:
        os.mknod(node, stat.S_IFCHR | 0o666, os.makedev(1, 3))
        return node
    except (PermissionError, OSError):
        return Path("/dev/null")


def _block_device(folder: Path) -> Path:
    node = folder / "block"
    try:
        os.mknod(node, stat.S_IFBLK | 0o600, os.makedev(7, 200))
    except (PermissionError, OSError):
        pytest.skip("mknod of a block device is not permitted here")
    return node


@pytest.fixture
def unix_socket(tmp_path: Path) -> Iterator[Path]:
    path = tmp_path / "sock"
    server = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    server.bind(str(path))
    try:
        yield path
    finally:
        server.close()


def _read_fifo(path: Path) -> tuple[threading.Thread, list[bytes]]:
    """A thread reading `path` (a FIFO) to its end; what it read lands in the list."""
    got: list[bytes] = []

    def read() -> None:
        with open(path, "rb") as fh:
            got.append(fh.read())

    thread = threading.Thread(target=read, daemon=True)
    thread.start()
    return thread, got


# --- the rule ------------------------------------------------------------------------------------


def test_a_regular_file_is_replaced_and_a_new_one_made(tmp_path: Path) -> None:
    old = tmp_path / "a.txt"
    old.write_text("old")
    write_text_atomic(old, "new")
    write_text_atomic(tmp_path / "b.txt", "fresh")
    assert old.read_text() == "new" and (tmp_path / "b.txt").read_text() == "fresh"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.txt", "b.txt"]  # no temporary left


def test_a_symlink_stays_a_link_and_its_target_is_written(tmp_path: Path) -> None:
    target = tmp_path / "real.txt"
    target.write_text("old")
    link = tmp_path / "link.txt"
    link.symlink_to(target)
    write_text_atomic(link, "new")
    assert link.is_symlink() and target.read_text() == "new"
    dangling = tmp_path / "dangling.txt"
    dangling.symlink_to(tmp_path / "later.txt")
    write_text_atomic(dangling, "made")
    assert dangling.is_symlink() and (tmp_path / "later.txt").read_text() == "made"


def test_a_character_device_is_written_through(tmp_path: Path) -> None:
    device = _char_device(tmp_path)
    write_text_atomic(device, "x" * 10_000)
    assert stat.S_ISCHR(os.stat(device).st_mode)
    link = tmp_path / "to-null.txt"
    link.symlink_to(device)
    write_text_atomic(link, "through a link")
    assert link.is_symlink() and stat.S_ISCHR(os.stat(device).st_mode)


def test_a_fifo_is_written_through(tmp_path: Path) -> None:
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    thread, got = _read_fifo(fifo)
    write_text_atomic(fifo, "down the pipe")
    thread.join(10)
    assert got == [b"down the pipe"] and stat.S_ISFIFO(os.stat(fifo).st_mode)


def test_a_socket_a_block_device_a_folder_and_a_link_loop_are_refused(
    tmp_path: Path, unix_socket: Path
) -> None:
    loop = tmp_path / "loop"
    loop.symlink_to(tmp_path / "loop")
    for path, says in (
        (unix_socket, "is a socket, not a regular file"),
        (tmp_path, "is a folder"),
        (loop, "symbolic links"),
    ):
        with pytest.raises(OutputError, match=says):
            write_text_atomic(path, "no")
    assert stat.S_ISSOCK(os.stat(unix_socket).st_mode) and loop.is_symlink()
    block = _block_device(tmp_path)
    with pytest.raises(OutputError, match="is a block device, not a regular file"):
        output_target(block)
    assert stat.S_ISBLK(os.stat(block).st_mode)


# --- through each command ------------------------------------------------------------------------

runner = CliRunner()


def _commands(tmp_path: Path) -> dict[str, Callable[[Path], list[str]]]:
    """Each writing command, given the path its named output goes to."""
    plan_out = tmp_path / "plan"
    made = runner.invoke(app, ["plan", str(CASE2), "--out", str(plan_out), "--no-plots"])
    assert made.exit_code == 0, made.output
    suite = tmp_path / "suite"
    suite.mkdir()
    (suite / "case2.yaml").write_text(CASE2.read_text())
    batch = ["batch", str(suite), "--seeds", "1", "--workers", "1", "--out", str(tmp_path / "batch")]
    return {
        "show": lambda p: ["show", str(CASE2), "--out", str(p) + ".png"],
        "view": lambda p: ["view", str(plan_out / "path.json"), "--out", str(p) + ".html"],
        "export-urdf": lambda p: ["export-urdf", str(CASE2), "--out", str(p) + ".urdf"],
        "batch --junit": lambda p: [*batch, "--junit", str(p) + ".xml"],
        "batch --ompl-log": lambda p: [*batch, "--ompl-log", str(p) + ".log"],
    }


@pytest.fixture(scope="module")
def commands(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Callable[[Path], list[str]]]:
    return _commands(tmp_path_factory.mktemp("commands"))


@pytest.mark.parametrize("command", ["show", "view", "export-urdf", "batch --junit", "batch --ompl-log"])
def test_each_command_writes_through_a_device_and_refuses_a_socket(
    command: str, commands: dict[str, Callable[[Path], list[str]]], tmp_path: Path
) -> None:
    device = _char_device(tmp_path)
    # The command adds its suffix to the name: a link of that name to the device.
    args = commands[command](tmp_path / "out")
    named = Path(next(a for a in args if a.startswith(str(tmp_path / "out"))))
    named.symlink_to(device)
    result = runner.invoke(app, args)
    assert result.exit_code == 0, result.output
    assert named.is_symlink() and stat.S_ISCHR(os.stat(device).st_mode)

    sock_args = commands[command](tmp_path / "sock")
    sock_path = Path(next(a for a in sock_args if a.startswith(str(tmp_path / "sock"))))
    server = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    server.bind(str(sock_path))
    try:
        refused = runner.invoke(app, sock_args)
    finally:
        server.close()
    assert refused.exit_code == 2, refused.output
    errors = [line for line in refused.stderr.splitlines() if line.strip()]
    assert len(errors) == 1 and "is a socket, not a regular file" in errors[0], refused.stderr
    assert stat.S_ISSOCK(os.stat(sock_path).st_mode)
