"""Outputs written all-or-nothing: a previous file is never lost.

Every output is first written into a private staging folder next to its
target (same file system), checked, and only then renamed over the target
in one step (``os.replace``).  When anything fails (a full disk, a folder
that is not writable, a writer that raises, Ctrl-C) the staging folders are
removed and every target keeps its previous content.  Targets that are not
regular files (``/dev/null``, ``/dev/full``, a pipe) are staged in the
system's temporary folder and copied into the target when committing, so
that the OS error of the device is reported.

A run killed outright (SIGKILL, a power cut) cannot remove its staging
folders.  Each folder therefore holds a ``.lock`` file that its run keeps
locked (``flock``) while it lives; the kernel drops the lock when the
process dies, however it dies.  The next run that stages an output in the
same folder removes the stale ones: folders named like a staging folder
whose lock it can take, and which hold nothing but the lock and files named
after their target.  A folder without a lock (written by an older version)
(or on a system without ``flock``) is removed only when it is older than
:data:`STALE_AGE_S`.
"""

from __future__ import annotations

import os
import re
import shutil
import signal
import stat
import tempfile
import threading
import time
import uuid
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

from .errors import OutputError

try:  # POSIX; elsewhere stale folders are recognised by their age alone
    import fcntl
except ImportError:  # pragma: no cover - Windows
    fcntl = None  # type: ignore[assignment]


def reason(exc: BaseException) -> str:
    """A one-line reason for ``exc``, without FreeCAD's exception dictionaries.

    Parameters
    ----------
    exc : BaseException

    Returns
    -------
    str
    """
    if isinstance(exc, OSError) and exc.strerror:
        return exc.strerror
    arg = exc.args[0] if exc.args else ""
    if isinstance(arg, dict):  # FreeCAD: {'sErrMsg': ..., 'sclassname': ...}
        arg = arg.get("sErrMsg") or arg.get("swhat") or ""
    text = " ".join(str(arg).split())
    return text or type(exc).__name__


#: Name of the lock file in each staging folder.
LOCK_NAME = ".lock"
#: Prefix of staging folders in the system's temporary folder (device targets).
DEVICE_PREFIX = "fixturing-stage-"
#: Age (s) after which a staging folder without a lock file counts as stale.
STALE_AGE_S = 3600.0
_SIBLING = re.compile(r"^\.(?P<target>.+)\.fixturing-[0-9a-f]{8}$")
_DEVICE = re.compile(r"^" + re.escape(DEVICE_PREFIX) + r"[A-Za-z0-9_]{8}$")


@dataclass
class _Staged:
    target: Path
    temp: Path
    folder: Path
    device: bool
    lock: int = -1


def _take_lock(folder: Path) -> int:
    """Create the folder's lock file already locked; returns its descriptor.

    The file is locked under a temporary name and then renamed to
    :data:`LOCK_NAME`, so that no other run can find it unlocked.
    """
    if fcntl is None:  # pragma: no cover - Windows
        return -1
    pending = folder / (LOCK_NAME + ".tmp")
    fd = os.open(pending, os.O_RDWR | os.O_CREAT | os.O_EXCL, 0o600)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        os.write(fd, f"{os.getpid()}\n".encode())
        os.replace(pending, folder / LOCK_NAME)
    except OSError:
        os.close(fd)
        raise
    return fd


def _removable(folder: Path, target_name: str | None) -> bool:
    """True when ``folder`` holds only what a staging folder holds: regular
    files, the lock or files named after the target (any file for a device
    target, ``target_name`` None)."""
    try:
        entries = list(os.scandir(folder))
    except OSError:
        return False
    for e in entries:
        if e.is_symlink() or not e.is_file(follow_symlinks=False):
            return False
        if e.name in (LOCK_NAME, LOCK_NAME + ".tmp"):
            continue
        if target_name is not None and not e.name.startswith(target_name):
            return False
    return True


def _remove_if_stale(folder: Path, target_name: str | None) -> bool:
    """Remove one staging folder left by a run that has died; True if removed."""
    try:
        if folder.is_symlink() or not folder.is_dir() or not _removable(folder, target_name):
            return False
        lock = folder / LOCK_NAME
        if fcntl is None or not lock.exists():
            if time.time() - folder.stat().st_mtime < STALE_AGE_S:
                return False  # being created now, or by an older version that may still run
            shutil.rmtree(folder, ignore_errors=True)
            return True
        fd = os.open(lock, os.O_RDWR)
    except OSError:
        return False
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            return False  # its run is alive
        shutil.rmtree(folder, ignore_errors=True)
        return True
    finally:
        os.close(fd)


def clean_stale(folder: str | os.PathLike) -> list[Path]:
    """Remove the staging folders that killed runs left in ``folder``.

    Parameters
    ----------
    folder : path
        A folder outputs are written to (its staging folders are hidden
        entries ``.NAME.fixturing-XXXXXXXX``), or the system's temporary
        folder (``fixturing-stage-XXXXXXXX``, staging of device targets).

    Returns
    -------
    list of Path
        The folders removed.  Folders of live runs, and anything that is not
        plainly a staging folder, are left alone; errors are ignored (a
        folder that cannot be read is simply not cleaned).
    """
    folder = Path(folder)
    removed: list[Path] = []
    try:
        names = os.listdir(folder)
    except OSError:
        return removed
    for name in names:
        m = _SIBLING.match(name)
        target_name = m.group("target") if m else None
        if m is None and not _DEVICE.match(name):
            continue
        path = folder / name
        if _remove_if_stale(path, target_name):
            removed.append(path)
    return removed


class AtomicOutputs:
    """A set of output files written all-or-nothing.

    Use as a context manager: :meth:`stage` each file, then :meth:`commit`.
    Leaving the block without committing (an exception, Ctrl-C) removes
    everything staged and leaves the targets as they were.
    """

    def __init__(self) -> None:
        self._staged: list[_Staged] = []

    def __enter__(self) -> "AtomicOutputs":
        return self

    def __exit__(self, *exc) -> None:
        self.abort()

    def stage(self, target: str | os.PathLike, write: Callable[[Path], object],
              verify: Callable[[Path], None] | None = None) -> Path:
        """Write one output into its staging folder and check it.

        Parameters
        ----------
        target : path
            The final file name.
        write : callable
            ``write(temp_path)`` writes the whole file at ``temp_path``
            (which has the target's file name, in another folder).
        verify : callable, optional
            ``verify(temp_path)`` raises ``ValueError`` (with the reason)
            when the written file is not complete.

        Returns
        -------
        Path
            The target.

        Raises
        ------
        OutputError
            The file cannot be written or fails the check; nothing is changed.
        """
        target = Path(target)
        if target.is_dir():
            raise OutputError(f"{target} is a folder; give a file name")
        device = target.exists() and not stat.S_ISREG(os.stat(target).st_mode)
        parent = target.parent if str(target.parent) else Path(".")
        for folder in (parent, *parent.parents):
            if folder.exists():
                if not folder.is_dir():
                    raise OutputError(f"cannot write {target}: {folder} is a file, not a folder")
                break
        try:
            if device:
                clean_stale(tempfile.gettempdir())
                folder = Path(tempfile.mkdtemp(prefix=DEVICE_PREFIX))
            else:
                parent.mkdir(parents=True, exist_ok=True)
                clean_stale(parent)
                folder = parent / f".{target.name}.fixturing-{uuid.uuid4().hex[:8]}"
                folder.mkdir()
        except OSError as exc:
            raise OutputError(f"cannot write {target}: {reason(exc)}") from exc
        staged = _Staged(target, folder / target.name, folder, device)
        self._staged.append(staged)
        try:
            staged.lock = _take_lock(folder)
        except OSError as exc:
            raise OutputError(f"cannot write {target}: {reason(exc)}") from exc
        kept = " (the previous file is kept)" if target.exists() and not device else ""
        try:
            write(staged.temp)
            if not staged.temp.is_file():
                raise ValueError("nothing was written")
            with open(staged.temp, "rb+") as fh:
                os.fsync(fh.fileno())
            if verify is not None:
                verify(staged.temp)
        except OutputError:
            raise
        except Exception as exc:  # noqa: BLE001 - any writer failure keeps the old file
            raise OutputError(f"cannot write {target}: {reason(exc)}{kept}") from exc
        return target

    def commit(self) -> list[Path]:
        """Move every staged file over its target.

        Devices are written first (they may fail, e.g. ``/dev/full``), then
        the regular files are renamed, with Ctrl-C held back meanwhile.

        Returns
        -------
        list of Path
            The targets, in staging order.
        """
        for s in self._staged:
            if s.device:
                try:
                    with open(s.target, "wb") as out, open(s.temp, "rb") as src:
                        shutil.copyfileobj(src, out)
                        out.flush()
                except OSError as exc:
                    raise OutputError(f"cannot write {s.target}: {reason(exc)}") from exc
        masked = threading.current_thread() is threading.main_thread() and hasattr(signal, "pthread_sigmask")
        if masked:
            old = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
        try:
            for s in self._staged:
                if s.device:
                    continue
                try:
                    if s.target.exists():
                        os.chmod(s.temp, stat.S_IMODE(os.stat(s.target).st_mode))
                    os.replace(s.temp, s.target)
                except OSError as exc:
                    raise OutputError(f"cannot write {s.target}: {reason(exc)}") from exc
                _sync_folder(s.target.parent)
        finally:
            if masked:
                signal.pthread_sigmask(signal.SIG_SETMASK, old)
        written = [s.target for s in self._staged]
        self.abort()
        return written

    def abort(self) -> None:
        """Remove every staging folder (targets are left as they are)."""
        for s in self._staged:
            shutil.rmtree(s.folder, ignore_errors=True)
            if s.lock >= 0:
                os.close(s.lock)
                s.lock = -1
        self._staged = []


def _sync_folder(folder: Path) -> None:
    """Make a rename durable (best effort: not every file system allows it)."""
    try:
        fd = os.open(folder if str(folder) else ".", os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def same_file(a: str | os.PathLike, b: str | os.PathLike) -> bool:
    """True when ``a`` and ``b`` name one file (same device and inode: hard
    links and symbolic links count); False when either does not exist."""
    try:
        sa, sb = os.stat(a), os.stat(b)
    except OSError:
        return False
    return (sa.st_dev, sa.st_ino) == (sb.st_dev, sb.st_ino)


__all__ = ["AtomicOutputs", "clean_stale", "same_file", "reason"]
