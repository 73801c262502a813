"""A run directory written as a unit: staged beside the target, then swapped in by one rename.

Every file of a run (trajectory.csv, summary.json, the figures, an ``--html`` inside it) is
written into a temporary directory next to the target.  :meth:`RunDir.commit` then carries
the target's other files over (hard links: ``design.json`` of ``gid-sim design`` stays) and
exchanges the two directories with Linux's ``renameat2(RENAME_EXCHANGE)``, one atomic step,
so a reader sees the whole previous run or the whole new one, never half of each.  Where the
file system cannot exchange, the old directory is renamed aside first (two renames, signals
blocked in between).  On any failure (an exception, Ctrl-C, SIGTERM, a full disk) the
staging directory is removed and the target is untouched.

A failure to write is a :class:`WriteError` (gid-sim exits with 3).  A target that holds a
run of another URDF or config is refused unless ``force`` (:meth:`RunDir.check`).
"""

from __future__ import annotations

import contextlib
import ctypes
import errno
import json
import os
import shutil
import signal
import tempfile
from pathlib import Path

from ..errors import GIDError

_RENAME_EXCHANGE = 2
_AT_FDCWD = -100


class WriteError(GIDError):
    """An output cannot be written (no space, a file-size limit, a read-only place): exit code 3."""

    exit_code = 3


def _exchange(a: Path, b: Path) -> bool:
    """Swap two paths atomically (Linux renameat2); False where the system or file system cannot."""
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        fn = libc.renameat2
    except (OSError, AttributeError):
        return False
    fn.argtypes = [ctypes.c_int, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_uint]
    if fn(_AT_FDCWD, os.fsencode(a), _AT_FDCWD, os.fsencode(b), _RENAME_EXCHANGE) == 0:
        return True
    err = ctypes.get_errno()
    if err in (errno.ENOSYS, errno.EINVAL, errno.ENOTSUP):
        return False
    raise OSError(err, os.strerror(err), str(b))


@contextlib.contextmanager
def signals_blocked():
    """SIGINT and SIGTERM held back (delivered after the block) while the swap happens."""
    sigs = {signal.SIGINT, signal.SIGTERM}
    old = signal.pthread_sigmask(signal.SIG_BLOCK, sigs)
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old)


def write_error(path: Path | str, exc: OSError) -> WriteError:
    return WriteError(f"cannot write {path}: {exc.strerror or exc}")


class RunDir:
    """Stage the files of a run beside ``target`` and swap them in on :meth:`commit`.

    Use as a context manager: ``path`` is the staging directory while the block runs; leaving
    the block without :meth:`commit` (an exception, a signal) removes it.
    """

    def __init__(self, target: str | os.PathLike, owner: dict[str, str] | None = None, force: bool = False):
        self.target = Path(target)
        self.owner = owner or {}
        self.force = force
        self.path: Path | None = None

    def check(self) -> None:
        """Refuse before any work: a target that is not a directory, or that holds another run."""
        t = self.target
        if t.exists() and not t.is_dir():
            raise GIDError(f"--out {t}: expected a directory, got an existing file")
        parent = t.resolve().parent
        probe = parent
        while not probe.exists():
            probe = probe.parent
        if not probe.is_dir():
            raise GIDError(f"--out {t}: {probe} is a file, not a directory")
        if not os.access(probe, os.W_OK | os.X_OK):
            raise WriteError(f"cannot write {t}: {probe} is not writable")
        summary = t / "summary.json"
        if self.force or not self.owner or not summary.is_file():
            return
        try:
            old = json.loads(summary.read_text())
        except (OSError, ValueError):
            return  # not a summary of ours: it is replaced like any run
        if not isinstance(old, dict):
            return
        differ = [k for k, v in self.owner.items() if isinstance(old.get(k), str) and old[k] != v]
        if differ:
            k = differ[0]
            raise GIDError(f"{t} holds a run of another {k} ({Path(old[k]).name}); pass --force to replace it, "
                           "or --out DIR")  # fmt: skip

    def __enter__(self) -> RunDir:
        self.check()
        parent = self.target.resolve().parent
        try:
            parent.mkdir(parents=True, exist_ok=True)
            self.path = Path(tempfile.mkdtemp(prefix=f".{self.target.name}.", suffix=".staging", dir=parent))
        except OSError as exc:
            raise write_error(self.target, exc) from None
        return self

    def __exit__(self, *exc) -> None:
        if self.path is not None:
            shutil.rmtree(self.path, ignore_errors=True)
            self.path = None

    def file(self, name: str) -> Path:
        """Where the run's file ``name`` is written while staging."""
        assert self.path is not None, "use RunDir as a context manager"
        return self.path / name

    def commit(self) -> None:
        """Carry the target's other files into the staging directory, then swap it into place."""
        assert self.path is not None
        staging, target = self.path, self.target
        try:
            if target.is_dir():
                for entry in target.iterdir():
                    dest = staging / entry.name
                    if dest.exists() or entry.name.endswith(".staging"):
                        continue
                    if entry.is_dir() and not entry.is_symlink():
                        shutil.copytree(entry, dest, symlinks=True, copy_function=_link_or_copy)
                    else:
                        _link_or_copy(entry, dest)
            os.chmod(staging, 0o755 & ~_umask())
            with signals_blocked():
                if not target.exists():
                    os.rename(staging, target)
                    self.path = None
                    return
                if _exchange(staging, target):
                    pass  # staging now holds the old run, removed by __exit__
                else:
                    aside = Path(tempfile.mkdtemp(prefix=f".{target.name}.", suffix=".old", dir=target.parent))
                    os.rename(target, aside / "run")
                    os.rename(staging, target)
                    self.path = aside
        except OSError as exc:
            raise write_error(target, exc) from None


def _link_or_copy(src, dst) -> None:
    try:
        os.link(src, dst, follow_symlinks=False)
    except OSError:
        shutil.copy2(src, dst, follow_symlinks=False)


def _umask() -> int:
    old = os.umask(0)
    os.umask(old)
    return old


__all__ = ["RunDir", "WriteError", "signals_blocked", "write_error"]
