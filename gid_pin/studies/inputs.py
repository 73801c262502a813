"""A run's input files as bytes, so that a worker on another machine needs none of the submitter's files.

A study's spec carries :class:`InputFiles`: the URDF, the YAML config and, when the config
names one, the ``robot.plant_urdf``.  A worker writes them once into a directory named after
their SHA-256 (:meth:`InputFiles.materialise`) and loads them from there, so the runs read
the same bytes wherever they run.  Meshes do not travel: the dynamics do not need them (the
MuJoCo plant strips visuals and collisions).
"""

from __future__ import annotations

import hashlib
import os
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

from ..errors import GIDError


@dataclass(frozen=True)
class InputFiles:
    """The bytes of a run's URDF, config and plant URDF (None when the config has none)."""

    urdf_name: str
    urdf: bytes = field(repr=False)
    config_name: str
    config: bytes = field(repr=False)
    plant_name: str | None = None
    plant: bytes | None = field(default=None, repr=False)

    @classmethod
    def read(cls, urdf: str | os.PathLike, config: str | os.PathLike,
             plant_urdf: str | os.PathLike | None = None) -> InputFiles:  # fmt: skip
        def data(p) -> bytes:
            try:
                return Path(p).read_bytes()
            except OSError as exc:
                raise GIDError(f"{p}: cannot be read ({exc.strerror})") from None

        plant = None if plant_urdf is None else Path(plant_urdf)
        return cls(Path(urdf).name, data(urdf), Path(config).name, data(config),
                   plant.name if plant else None, data(plant) if plant else None)  # fmt: skip

    @property
    def digest(self) -> str:
        h = hashlib.sha256()
        parts = (self.urdf_name, self.urdf, self.config_name, self.config, self.plant_name or "", self.plant or b"")
        for part in parts:
            h.update(part.encode() if isinstance(part, str) else part)
            h.update(b"\0")
        return h.hexdigest()[:24]

    def materialise(self, root: str | os.PathLike | None = None) -> tuple[str, str, list[str]]:
        """Write the files (once) under ``root`` (default: the system's temporary directory).

        Returns the URDF's path, the config's path, and the overrides that point the config's
        ``robot.plant_urdf`` at its copy.
        """
        base = Path(root) if root is not None else Path(tempfile.gettempdir()) / "gid_pin_inputs"
        d = base / self.digest
        if not d.is_dir():
            base.mkdir(parents=True, exist_ok=True)
            tmp = Path(tempfile.mkdtemp(prefix=f".{self.digest}.", dir=base))
            (tmp / self.urdf_name).write_bytes(self.urdf)
            (tmp / self.config_name).write_bytes(self.config)
            if self.plant_name is not None and self.plant is not None:
                (tmp / "plant").mkdir()
                (tmp / "plant" / self.plant_name).write_bytes(self.plant)
            try:
                os.rename(tmp, d)
            except OSError:  # another worker on this machine wrote the same files first
                for p in sorted(tmp.rglob("*"), reverse=True):
                    p.rmdir() if p.is_dir() else p.unlink()
                tmp.rmdir()
        extra = [f"robot.plant_urdf={d / 'plant' / self.plant_name}"] if self.plant_name else []
        return str(d / self.urdf_name), str(d / self.config_name), extra


def materialise_text(name: str, text: str, root: str | os.PathLike | None = None) -> str:
    """Write ``text`` (once) as ``name`` in a directory named after its SHA-256 under ``root`` (default: the system's
    temporary directory), as :meth:`InputFiles.materialise` does; its path."""
    base = Path(root) if root is not None else Path(tempfile.gettempdir()) / "gid_pin_inputs"
    data = text.encode()
    d = base / hashlib.sha256(name.encode() + b"\0" + data).hexdigest()[:24]
    path = d / name
    if not path.is_file():
        d.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{name}.", dir=d)
        with os.fdopen(fd, "wb") as f:
            f.write(data)
        os.replace(tmp, path)  # another worker writing the same bytes at once writes the same file
    return str(path)


__all__ = ["InputFiles", "materialise_text"]
