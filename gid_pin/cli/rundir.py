"""A run directory written as a unit: staged beside the target, then swapped in by one rename.

Every file of a run (trajectory.csv, summary.json, the figures, an ``--html`` inside it) is
written into a temporary directory next to the target.  :meth:`RunDir.commit` then carries
the target's other files over (hard links: ``design.json`` of ``gid-sim design`` stays) and
exchanges the two directories with Linux's ``renameat2(RENAME_EXCHANGE)``, one atomic step,
so a reader sees the whole previous run or the whole new one, never half of each.  Where the
file system cannot exchange, the old directory is renamed aside first (two renames, signals
blocked in between).  The old run is removed in the same block, so a signal cannot leave it beside
the new one; staging directories a killed run left behind are removed by the next run
(:func:`remove_stale`).  On any failure (an exception, Ctrl-C, SIGTERM, a full disk) the
staging directory is removed and the target is untouched.

A failure to write is a :class:`WriteError` (gid-sim exits with 3).  A target that holds a
run of another URDF or config is refused unless ``force`` (:meth:`RunDir.check`).
"""

from __future__ import annotations

import ctypes
import errno
import json
import os
import shutil
import tempfile
import time
from collections.abc import Collection
from pathlib import Path

from ..errors import GIDError
from ..limits import echo
from ..signals import signals_blocked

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


def write_error(path: Path | str, exc: OSError) -> WriteError:
    return WriteError(f"cannot write {path}: {exc.strerror or exc}")


#: a staging or set-aside directory with no live owner and no pid in its name is stale after this long [s]
STALE_AFTER_S = 60.0


class RunDir:
    """Stage the files of a run beside ``target`` and swap them in on :meth:`commit`.

    Use as a context manager: ``path`` is the staging directory while the block runs; leaving
    the block without :meth:`commit` (an exception, a signal) removes it.  ``own``: the names of the
    files this command writes; with those the previous run recorded in its summary.json (``files``),
    they are not carried over from the target, so a directory holds one run, not two.
    """

    def __init__(self, target: str | os.PathLike, owner: dict[str, str] | None = None, force: bool = False,
                 own: Collection[str] = ()):  # fmt: skip
        self.given = Path(target)
        #: a symbolic link to a directory is written through: the run goes where it points, the link stays
        self.target = self.given.resolve() if self.given.is_symlink() and self.given.is_dir() else self.given
        self.owner = owner or {}
        self.force = force
        self.own = set(own)
        self.path: Path | None = None
        self.committed = False  #: the new run is in place (a signal after this leaves it whole)

    def check(self) -> None:
        """Refuse before any work: a target that is not a directory, or that holds another run."""
        t = self.target
        if self.given.is_symlink() and not self.given.exists():
            raise GIDError(f"--out {self.given}: a symbolic link to nothing (expected a directory, or a link to one)")
        if t.exists() and not t.is_dir():
            raise GIDError(f"--out {t}: expected a directory, got an existing file")
        parts = t.parts
        for i, part in enumerate(parts):  # out/../x needs out: the system walks through it, missing or not
            if part == ".." and i and not Path(*parts[:i]).is_dir():
                raise GIDError(f"--out {t}: {Path(*parts[:i])} is not a directory (a path through '..' needs it)")
        parent = t.resolve().parent
        probe = parent
        while not probe.exists():
            probe = probe.parent
        if not probe.is_dir():
            raise GIDError(f"--out {t}: {probe} is a file, not a directory")
        if not os.access(probe, os.W_OK | os.X_OK):
            raise WriteError(f"cannot write {t}: {probe} is not writable")
        old = self._old_summary()
        if self.force or not self.owner or old is None:
            return
        differ = [k for k, v in self.owner.items() if isinstance(old.get(k), str) and old[k] != v]
        if differ:
            k = differ[0]
            name = Path(old[k]).name  # from a file: quoted as it is only where it cannot speak to the terminal
            shown = name if name.isprintable() and len(name) <= 200 else echo(name, path=True)
            raise GIDError(f"{t} holds a run of another {k} ({shown}); pass --force to replace it, or --out DIR")

    #: the files that record whose run a directory holds: a run's summary.json, an identification's identify.json
    RECORDS = ("summary.json", "identify.json")

    def _old_summary(self) -> dict | None:
        """The target's record (summary.json, else identify.json), when it is one of ours (a mapping); else None."""
        summary = next((self.target / r for r in self.RECORDS if (self.target / r).is_file()), None)
        if summary is None:
            return None
        try:
            if summary.stat().st_size > 10_000_000:
                return None
            old = json.loads(summary.read_bytes().decode("utf-8"))
        except (OSError, ValueError, RecursionError):  # UnicodeDecodeError and JSONDecodeError are ValueErrors
            return None  # not a summary of ours: it is replaced like any run
        return old if isinstance(old, dict) else None

    def previous_files(self) -> set[str]:
        """The files of the target that the previous run wrote: this command's own, and those its summary lists."""
        old = self._old_summary() or {}
        listed = old.get("files")
        names = {f for f in listed if isinstance(f, str) and f == Path(f).name} if isinstance(listed, list) else set()
        return self.own | names

    def __enter__(self) -> RunDir:
        self.check()
        parent = self.target.resolve().parent
        try:
            parent.mkdir(parents=True, exist_ok=True)
            remove_stale(parent, self.target.name)
            self.path = Path(tempfile.mkdtemp(prefix=f".{self.target.name}.{os.getpid()}-", suffix=".staging",
                                              dir=parent))  # fmt: skip
        except OSError as exc:
            raise write_error(self.target, exc) from None
        return self

    def __exit__(self, *exc) -> None:
        if self.path is not None:
            with signals_blocked():  # a second Ctrl-C must not leave half a staging directory behind
                shutil.rmtree(self.path, ignore_errors=True)
            self.path = None

    def file(self, name: str) -> Path:
        """Where the run's file ``name`` is written while staging."""
        assert self.path is not None, "use RunDir as a context manager"
        return self.path / name

    def commit(self) -> None:
        """Carry the target's other files into the staging directory, swap it into place, remove the old run.

        The swap and the removal of the old run happen with SIGINT and SIGTERM held back, so a signal
        arrives either before (the previous run stays) or after (the new run is whole, and nothing of the
        old one is left beside it).
        """
        assert self.path is not None
        staging, target = self.path, self.target
        try:
            if target.is_dir():
                skip = self.previous_files()
                for entry in target.iterdir():
                    dest = staging / entry.name
                    if dest.exists() or entry.name.endswith(".staging") or entry.name in skip:
                        continue
                    if entry.is_dir() and not entry.is_symlink():
                        shutil.copytree(entry, dest, symlinks=True, copy_function=_link_or_copy)
                    else:
                        _link_or_copy(entry, dest)
            os.chmod(staging, 0o755 & ~_umask())
            with signals_blocked():
                if not target.exists():
                    os.rename(staging, target)
                elif _exchange(staging, target):
                    shutil.rmtree(staging, ignore_errors=True)  # staging now holds the old run
                else:
                    aside = Path(tempfile.mkdtemp(prefix=f".{target.name}.{os.getpid()}-", suffix=".old",
                                                  dir=target.parent))  # fmt: skip
                    os.rename(target, aside / "run")
                    os.rename(staging, target)
                    shutil.rmtree(aside, ignore_errors=True)
                self.path = None
                self.committed = True
        except OSError as exc:
            raise write_error(target, exc) from None


def _owner_pid(name: str, prefix: str) -> int | None:
    """The pid in a staging name ``.NAME.PID-XXXX.staging`` (None for a name without one)."""
    head = name[len(prefix) :].split("-", 1)[0]
    return int(head) if head.isdigit() else None


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def remove_stale(parent: Path, name: str) -> list[Path]:
    """Remove the staging and set-aside directories of ``name`` in ``parent`` that no live gid-sim owns: what a
    run killed at the wrong moment (SIGKILL, a power cut) leaves behind.  Returns what it removed."""
    prefix = f".{name}."
    removed = []
    for entry in parent.iterdir():
        if not (entry.name.startswith(prefix) and entry.name.endswith((".staging", ".old")) and entry.is_dir()):
            continue
        pid = _owner_pid(entry.name, prefix)
        if pid is not None:
            stale = pid != os.getpid() and not _alive(pid)
        else:  # an older gid_pin's name, without the pid: stale once it is not fresh
            try:
                stale = time.time() - entry.stat().st_mtime > STALE_AFTER_S
            except OSError:
                stale = False
        if stale:
            with signals_blocked():
                shutil.rmtree(entry, ignore_errors=True)
            removed.append(entry)
    return removed


def _link_or_copy(src, dst) -> None:
    try:
        os.link(src, dst, follow_symlinks=False)
    except OSError:
        shutil.copy2(src, dst, follow_symlinks=False)


def _umask() -> int:
    old = os.umask(0)
    os.umask(old)
    return old


__all__ = ["RunDir", "WriteError", "remove_stale", "signals_blocked", "write_error"]
