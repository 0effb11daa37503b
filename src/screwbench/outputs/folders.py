"""Output folders screwbench owns: it writes only into a folder it created (marked with a
`.screwbench` file), replaces a run folder only as a whole and atomically, and never deletes a
folder it did not create.

Every output folder (a run, a sweep, a comparison, a report, a jamming diagram) is checked
before anything is simulated (`check_folder`): it must be new, empty, or a screwbench folder of
the same kind; its nearest existing parent must be a writable folder; and it must not be the
current directory, one of its parents, or the home folder. A problem is a `ConfigError` naming
the flag and the folder (the CLI prints it and exits 2).

A folder a study writes rows into (a sweep, a report) is held by one screwbench at a time
(`folder_lock`: a `flock` on `.screwbench.lock`, which the kernel releases when its holder
ends, killed or not); a second writer is refused naming the first one's pid. Every folder and
file screwbench makes gets the mode the umask gives (`os.makedirs` and `open` would).
"""

from __future__ import annotations

import ctypes
import json
import os
import re
import shutil
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from screwbench.errors import ConfigError
from screwbench.version import __version__

MARKER = ".screwbench"


def kind_of(folder: Path) -> str | None:
    """The kind of screwbench folder `folder` is (None: not one)."""
    try:
        return json.loads((Path(folder) / MARKER).read_text()).get("kind")
    except (OSError, ValueError, AttributeError):
        return None


def check_folder(folder: Path, kind: str, flag: str = "--out") -> None:
    """Raise `ConfigError` if screwbench may not write a `kind` folder at `folder` (module
    docstring); creates nothing."""
    if str(folder) == "":
        raise ConfigError(flag, "is empty; give a folder name")
    folder = Path(folder).expanduser()
    resolved = folder.resolve()
    cwd, home = Path.cwd().resolve(), Path.home().resolve()
    if resolved in (cwd, *cwd.parents) or resolved == home:
        raise ConfigError(
            flag,
            f"{folder}: refusing to write into the current folder, one of its parents or the "
            "home folder; give a new folder name",
        )
    if resolved.exists():
        if not resolved.is_dir():
            raise ConfigError(flag, f"{folder}: exists and is not a folder")
        found = kind_of(resolved)
        if found is None and any(resolved.iterdir()):
            raise ConfigError(
                flag,
                f"{folder}: exists and is not a screwbench {kind} folder (no {MARKER} marker); "
                "give a new folder, or empty it yourself",
            )
        if found is not None and found != kind:
            raise ConfigError(flag, f"{folder}: is a screwbench {found} folder, not a {kind} one")
        if not os.access(resolved, os.W_OK | os.X_OK):
            raise ConfigError(flag, f"{folder}: not writable")
        return
    parent = resolved.parent
    while not parent.exists():
        parent = parent.parent
    if not parent.is_dir():
        raise ConfigError(flag, f"{folder}: {parent} is not a folder")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise ConfigError(flag, f"{folder}: cannot create it, {parent} is not writable")


def claim_folder(folder: Path, kind: str, flag: str = "--out") -> Path:
    """Check `folder` (`check_folder`), create it if needed and mark it as screwbench's."""
    check_folder(folder, kind, flag)
    folder = Path(folder).expanduser()
    folder.mkdir(parents=True, exist_ok=True, mode=0o777)  # (less the umask)
    if kind_of(folder) is None:
        mark(folder, kind)
    return folder


def mark(folder: Path, kind: str) -> None:
    """Write the marker that makes `folder` a screwbench `kind` folder."""
    (Path(folder) / MARKER).write_text(json.dumps({"kind": kind, "version": __version__}) + "\n")


def file_target(path: Path, flag: str, ours: str | None = None) -> None:
    """Raise `ConfigError` if a single output file cannot be written at `path`: its folder must
    exist and be writable, `path` must not be a folder, and an existing file is replaced only if
    screwbench wrote it (its first 4 kB match the regular expression `ours` from their start;
    None: never).

    Args:
        path: the file to write.
        flag: the option that named it (for the error).
        ours: how every file of this kind that screwbench writes begins (a regular expression).
    """
    path = Path(path).expanduser()
    if path.is_dir():
        raise ConfigError(flag, f"{path}: is a folder, not a file name")
    parent = path.resolve().parent
    if not parent.is_dir():
        raise ConfigError(flag, f"{path}: folder {parent} does not exist")
    if not os.access(parent, os.W_OK | os.X_OK) or (path.exists() and not os.access(path, os.W_OK)):
        raise ConfigError(flag, f"{path}: not writable")
    if path.exists() and not _written_by_us(path, ours):
        raise ConfigError(
            flag,
            f"{path}: exists and was not written by screwbench; give a new file name, or "
            "remove it yourself",
        )


def _written_by_us(path: Path, ours: str | None) -> bool:
    if ours is None:
        return False
    try:
        with open(path, "rb") as f:
            head = f.read(4096).decode("utf-8", errors="replace")
    except OSError:
        return False
    return re.match(ours, head) is not None


def write_file(path: Path, text: str) -> None:
    """Write `text` to `path` atomically: a reader (or an interrupt) never sees half a file.

    The file gets the mode an `open(path, "w")` would give it: an existing file's, else 0666
    less the umask.
    """
    path = Path(path).expanduser()
    mode = path.stat().st_mode & 0o7777 if path.exists() else umask_mode(0o666)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", dir=path.resolve().parent)
    try:
        with os.fdopen(fd, "w") as f:
            f.write(text)
        os.chmod(tmp, mode)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def umask_mode(base: int) -> int:
    """`base` (0o777 for a folder, 0o666 for a file) less the process's umask."""
    umask = os.umask(0)
    os.umask(umask)
    return base & ~umask


STAGING_PREFIX = "."  # a staging folder is hidden: `.<target>.<random>`


def staging_folder(target: Path) -> Path:
    """A new hidden folder beside `target`, to write into before `replace_folder` (with the
    mode the umask gives a folder; mkdtemp alone makes it 0700)."""
    target = Path(target)
    target.parent.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(prefix=f"{STAGING_PREFIX}{target.name}.", dir=target.parent))
    os.chmod(staging, umask_mode(0o777))
    return staging


def remove_stale_staging(folder: Path) -> list[str]:
    """Remove the staging folders a killed writer left in `folder` (hidden folders that are
    screwbench run folders, or empty); returns their names. Only in a folder the caller holds
    the lock of: nobody else writes there."""
    removed: list[str] = []
    if not Path(folder).is_dir():
        return removed
    for entry in Path(folder).iterdir():
        if not (entry.name.startswith(STAGING_PREFIX) and entry.is_dir()):
            continue
        if kind_of(entry) == "run" or not any(entry.iterdir()):
            shutil.rmtree(entry, ignore_errors=True)
            removed.append(entry.name)
    return removed


def replace_folder(staging: Path, target: Path, kind: str) -> None:
    """Move the finished `staging` folder to `target` as a whole.

    An existing `target` must be a screwbench `kind` folder; it is swapped with the new one in
    one atomic step where the file system allows (renameat2 RENAME_EXCHANGE), then removed.

    Raises:
        ConfigError: `target` exists and is not a screwbench `kind` folder (nothing is touched).
    """
    staging, target = Path(staging), Path(target)
    if target.is_dir() and not any(target.iterdir()):  # an empty --out: the run's folder now
        target.rmdir()
    if not target.exists():
        staging.rename(target)
        return
    if kind_of(target) != kind:
        raise ConfigError(
            str(target), f"exists and is not a screwbench {kind} folder; not replaced"
        )
    if _exchange(staging, target):  # staging now holds the old folder
        shutil.rmtree(staging, ignore_errors=True)
        return
    old = Path(tempfile.mkdtemp(prefix=f".{target.name}.old.", dir=target.parent))
    os.rename(target, old / target.name)
    staging.rename(target)
    shutil.rmtree(old, ignore_errors=True)


_RENAME_EXCHANGE = 2
_AT_FDCWD = -100


def _exchange(a: Path, b: Path) -> bool:
    """Swap two paths atomically (Linux renameat2); False where that is not available."""
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        renameat2 = libc.renameat2
    except (OSError, AttributeError):
        return False
    renameat2.argtypes = [
        ctypes.c_int,
        ctypes.c_char_p,
        ctypes.c_int,
        ctypes.c_char_p,
        ctypes.c_uint,
    ]
    result = renameat2(_AT_FDCWD, os.fsencode(a), _AT_FDCWD, os.fsencode(b), _RENAME_EXCHANGE)
    return result == 0


LOCK = ".screwbench.lock"
_HELD: set[Path] = set()  # the folders this process holds


def held_lock(folder: Path) -> bool:
    """Whether this process holds `folder`'s lock now."""
    return Path(folder).expanduser().resolve() in _HELD


class FolderInUseError(ConfigError):
    """Another screwbench writes into this folder now."""


@contextmanager
def folder_lock(folder: Path, flag: str = "--out") -> Iterator[None]:
    """Hold `folder` for this process while the block runs (module docstring).

    Raises:
        FolderInUseError: another process holds it (its pid named).
    """
    import fcntl

    path = Path(folder) / LOCK
    fd = os.open(path, os.O_RDWR | os.O_CREAT, umask_mode(0o666))
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = os.pread(fd, 32, 0).decode(errors="replace").strip() or "?"
            raise FolderInUseError(
                flag,
                f"{folder}: another screwbench (pid {holder}) is writing into it; wait for it, "
                "or give another folder",
            ) from None
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
        key = Path(folder).expanduser().resolve()
        _HELD.add(key)
        try:
            yield
        finally:
            _HELD.discard(key)
    finally:
        os.close(fd)  # (releases the lock)
