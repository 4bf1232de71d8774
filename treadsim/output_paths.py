"""Output files and folders: checked before any work, written whole or not at all.

* :func:`check_output_file` and :func:`check_output_folder` look at a path before a run
  (bad input, :class:`~treadsim.errors.TreadsimError` or ``FileExistsError``: exit 2):
  the target is not a folder, not a dangling link, not under ``/proc``, ``/sys`` or
  ``/dev``; its folder exists (or can be created) and a file can be created there.
* :func:`publish_bytes` writes a file's bytes to a unique temporary name beside the
  target (created with the permissions the umask gives a new file), syncs it and renames
  it into place; a signal is held back meanwhile (:func:`treadsim.interrupts.deferred`)
  and the temporary file is removed on every failure, so the target is the complete file
  or untouched.
* :class:`ResultNotSaved`: an OS error after the work was done (ENOSPC, EACCES, EROFS,
  EIO ...), one line naming the file: exit 1, not "bad input".
"""

from __future__ import annotations

import contextlib
import errno
import os
import secrets
import stat
import tempfile
from collections.abc import Iterator
from pathlib import Path

from .errors import TreadsimError
from .interrupts import deferred

__all__ = ["ResultNotSaved", "check_output_file", "check_output_folder", "publish_bytes",
           "temporary_beside", "os_error_text", "default_output"]

SYSTEM_TREES = ("/proc", "/sys", "/dev")
"""Kernel file systems: never a place for results."""


class ResultNotSaved(TreadsimError):
    """An OS error while writing results after the work was done (exit 1)."""


def os_error_text(err: OSError) -> str:
    """``"No space left on device (ENOSPC)"``: the reason of an OS error in words."""
    code = errno.errorcode.get(err.errno or 0)
    reason = err.strerror or str(err)
    return f"{reason} ({code})" if code else reason


def default_output(scenario_file: Path) -> Path:
    """The default results file of ``treadsim run SCENARIO``: the scenario file's stem
    with ``.h5``, in the current folder (``scenarios/wet.toml`` -> ``./wet.h5``)."""
    return Path(f"{Path(scenario_file).stem}.h5")


def _refuse_name(path: Path, what: str, file: bool = True) -> None:
    """A NUL, a ``file`` path that names no file, a place under a system tree."""
    text = str(path)
    if "\x00" in text:
        raise TreadsimError(f"{what} {text[:80]!r} contains a NUL character")
    if file and (not text or path.name in ("", ".", "..")):
        raise TreadsimError(f"{what} {text[:80]!r} names no file")
    resolved = os.path.realpath(path)
    for tree in SYSTEM_TREES:
        if resolved == tree or resolved.startswith(tree + os.sep):
            raise TreadsimError(f"{what} {text[:80]} is under {tree}: not a place for results")


def _creatable_in(folder: Path, what: str, path: Path) -> None:
    """``folder`` (or its nearest existing ancestor, where the folders will be created)
    is a folder in which a file can be created: tried with a temporary file."""
    probe = folder
    while not probe.exists():
        if probe.is_symlink():
            raise TreadsimError(f"{what} {path}: {probe} is a dangling symbolic link")
        if probe.parent == probe:
            break
        probe = probe.parent
    if not probe.is_dir():
        raise TreadsimError(f"{what} {path}: {probe} is not a folder")
    try:
        with tempfile.TemporaryFile(dir=probe, prefix=".treadsim-probe-"):
            pass
    except OSError as err:
        raise TreadsimError(f"{what} {path}: cannot create a file in {probe}: "
                            f"{os_error_text(err)}") from None


def check_output_file(path: Path, overwrite: bool, what: str = "output") -> None:
    """Check before any work that ``path`` can be written as a new (or, with
    ``overwrite``, a replacing) regular file.

    Raises:
        TreadsimError: a folder, a dangling link, a special file, a system tree, a
            parent that is no folder or has no room for a file.
        FileExistsError: ``path`` exists and ``overwrite`` is False.
    """
    path = Path(path)
    _refuse_name(path, what)
    if path.is_symlink() and not path.exists():
        raise TreadsimError(f"{what} {path} is a dangling symbolic link")
    if path.is_dir():
        raise TreadsimError(f"{what} {path} is a folder, not a file")
    if path.exists():
        if not path.is_file():
            raise TreadsimError(f"{what} {path} exists and is not a regular file")
        if not overwrite:
            raise FileExistsError(f"{path} exists; use --overwrite to replace it")
    _creatable_in(path.parent, what, path)


def check_output_folder(folder: Path, what: str = "plots folder") -> None:
    """Check before any work that files can be created in ``folder`` (created later if
    it does not exist yet).

    Raises:
        TreadsimError: not a folder, a dangling link, a system tree, no room for a file.
    """
    folder = Path(folder)
    _refuse_name(folder, what, file=False)
    if folder.is_symlink() and not folder.exists():
        raise TreadsimError(f"{what} {folder} is a dangling symbolic link")
    if folder.exists() and not folder.is_dir():
        raise TreadsimError(f"{what} {folder} exists and is not a folder")
    _creatable_in(folder, what, folder)


@contextlib.contextmanager
def temporary_beside(target: Path) -> Iterator[Path]:
    """A unique, new temporary file name in the folder of ``target`` (the folder is
    created if needed); the file is removed at the end unless it was renamed away.

    The file is created with the permissions the process's umask gives a new file
    (``0o666 & ~umask``), or those of ``target`` when it is a file already, so that the
    file renamed onto the target has the permissions writing the target with ``open``
    would leave (``tempfile.mkstemp`` creates its files readable by their owner alone)."""
    target = Path(target)
    target.parent.mkdir(parents=True, exist_ok=True)
    while True:
        tmp = target.parent / f".{target.name}.{secrets.token_hex(6)}.tmp"
        try:
            fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
        except FileExistsError:
            continue
        break
    os.close(fd)
    try:
        if target.is_file():
            os.chmod(tmp, stat.S_IMODE(target.stat().st_mode))
        yield tmp
    finally:
        with contextlib.suppress(FileNotFoundError):
            tmp.unlink()


def publish_bytes(data: bytes | memoryview, target: Path, *, overwrite: bool) -> Path:
    """Write ``data`` to ``target`` whole or not at all.

    The bytes go to a unique temporary file beside the target (plain ``os.write`` and
    ``fsync``: any OS error, e.g. ENOSPC, comes back as an ``OSError`` with the
    temporary file removed), which is then renamed onto the target (``overwrite``) or
    linked to it only if the target still does not exist. Signals are held back until
    the file is in place or removed.

    Raises:
        FileExistsError: ``target`` exists (now) and ``overwrite`` is False.
        OSError: the write failed; nothing of it is left.
    """
    target = Path(target)
    with deferred(), temporary_beside(target) as tmp:
        fd = os.open(tmp, os.O_WRONLY | os.O_TRUNC | getattr(os, "O_BINARY", 0))
        try:
            view = memoryview(data).cast("B")
            while view:
                written = os.write(fd, view)
                view = view[written:]
            os.fsync(fd)
        finally:
            os.close(fd)
        if overwrite:
            os.replace(tmp, target)
        else:
            _publish_new(tmp, target)
        _sync_folder(target.parent)
    return target


def _publish_new(tmp: Path, target: Path) -> None:
    """Move the finished ``tmp`` to ``target`` only if ``target`` still does not exist.

    A hard link fails atomically on an existing name, so a file that another process
    created after the first check is never replaced; where the file system has no hard
    links the check and the rename are as close together as Python allows."""
    try:
        os.link(tmp, target)
    except FileExistsError:
        raise FileExistsError(
            f"{target} exists; pass overwrite=True (--overwrite) to replace it") from None
    except OSError as err:
        if err.errno not in (errno.EPERM, errno.ENOTSUP, errno.EOPNOTSUPP, errno.EXDEV,
                             errno.EMLINK, errno.ENOSYS):
            raise
        if target.exists():   # no hard links here (some network and FAT file systems)
            raise FileExistsError(
                f"{target} exists; pass overwrite=True (--overwrite) to replace it") from None
        os.replace(tmp, target)


def _sync_folder(folder: Path) -> None:
    """Make the rename durable (best effort: not every system can open a folder)."""
    with contextlib.suppress(OSError):
        fd = os.open(folder, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)
