"""Trajectory files of ``python -m cbfkit reproduce NAME --save-trajectories DIR``.

:class:`TrajectoryDir` checks the folder *before* anything is computed (it must be a folder,
creatable and writable; an empty name is refused), stages the CSV texts in memory while the
experiment runs and writes them only at :meth:`TrajectoryDir.commit`, each one atomically (a
temporary file in the same folder, then a link or ``os.replace``), never through a symlink, and
without overwriting an existing file unless ``force``. An interrupted or failed run therefore
leaves no partial file (and removes the folder if it created it and left it empty).
"""
from __future__ import annotations

import io
import os
import tempfile

import numpy as np

from ..errors import CbfkitError

__all__ = ["TrajectoryDir", "save_files", "write_text_atomic", "csv_text"]


def csv_text(columns: list[np.ndarray], header: str) -> str:
    """CSV text (``np.savetxt`` format) of equally long 1-D columns under a ``header`` line."""
    buf = io.StringIO()
    np.savetxt(buf, np.column_stack(columns), delimiter=",", header=header, comments="")
    return buf.getvalue()


def _check_name(name: str) -> str:
    if not name or os.path.basename(name) != name or name in (".", ".."):
        raise CbfkitError(f"trajectory file name must be a plain file name, got {name!r}")
    return name


def _umask() -> int:
    """The process's umask (read by setting it and restoring it at once)."""
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def write_text_atomic(path: str, text: str, *, force: bool = False) -> None:
    """Write ``text`` to ``path`` atomically: a temporary file in the same folder, then a hard
    link (no overwrite) or, with ``force``, ``os.replace``. A symlink at ``path`` is never
    followed: it is refused.

    Raises
    ------
    CbfkitError
        ``path`` is a symlink, a folder, or (without ``force``) an existing file.
    OSError
        The folder cannot be written.
    """
    folder = os.path.dirname(path) or "."
    if os.path.islink(path):
        raise CbfkitError(f"{path} is a symbolic link; refusing to write through it")
    if os.path.isdir(path):
        raise CbfkitError(f"{path} is a folder, not a file")
    if os.path.lexists(path) and not force:
        raise CbfkitError(f"{path} exists; pass --force to overwrite it")
    fd, tmp = tempfile.mkstemp(dir=folder, prefix="." + os.path.basename(path) + ".", suffix=".tmp")
    try:
        os.fchmod(fd, 0o666 & ~_umask())     # mkstemp creates 0600; a file gets the umask's mode
        with os.fdopen(fd, "w") as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())
        if force:
            os.replace(tmp, path)            # replaces a file or a link, never writes through it
        else:
            try:
                os.link(tmp, path)           # atomic, fails if path appeared meanwhile
            except FileExistsError:
                raise CbfkitError(f"{path} exists; pass --force to overwrite it") from None
    finally:
        if os.path.lexists(tmp):
            os.unlink(tmp)


class TrajectoryDir:
    """The output folder of one run (see the module docstring).

    Parameters
    ----------
    path : folder name; created (with parents) if missing
    force : overwrite existing files of the same name (never symlinks or folders)

    Raises
    ------
    CbfkitError
        ``path`` is empty, exists but is not a folder, cannot be created or is not writable.
    """

    def __init__(self, path: str, *, force: bool = False):
        if not isinstance(path, str) or not path.strip():
            raise CbfkitError(f"--save-trajectories must name a folder, got {path!r}")
        self.path, self.force = path, bool(force)
        self.files: dict[str, str] = {}
        self._created: list[str] = []
        if os.path.lexists(path) and not os.path.isdir(path):
            raise CbfkitError(f"--save-trajectories {path}: exists and is not a folder")
        missing, p = [], os.path.abspath(path)
        while not os.path.lexists(p):
            missing.append(p)
            p = os.path.dirname(p)
        try:
            for d in reversed(missing):
                os.mkdir(d)
                self._created.append(d)
            fd, probe = tempfile.mkstemp(dir=path, prefix=".cbfkit-write-test.")
            os.close(fd)
            os.unlink(probe)
        except OSError as e:
            self.discard()
            raise CbfkitError(f"--save-trajectories {path}: cannot write there "
                              f"({e.strerror or type(e).__name__})") from None

    def add(self, name: str, text: str) -> None:
        """Stage one file (written by :meth:`commit`)."""
        name = _check_name(name)
        if name in self.files:
            raise CbfkitError(f"trajectory file {name!r} staged twice")
        self.files[name] = text

    def commit(self) -> list[str]:
        """Write every staged file atomically; conflicts are checked for all files first, so
        a refused run writes nothing. Returns the paths written."""
        targets = [(os.path.join(self.path, n), t) for n, t in self.files.items()]
        for p, _ in targets:
            if os.path.islink(p):
                raise CbfkitError(f"{p} is a symbolic link; refusing to write through it")
            if os.path.isdir(p):
                raise CbfkitError(f"{p} is a folder, not a file")
            if os.path.lexists(p) and not self.force:
                raise CbfkitError(f"{p} exists; pass --force to overwrite it")
        written = []
        for p, t in targets:
            write_text_atomic(p, t, force=self.force)
            written.append(p)
        self.files = {}
        return written

    def discard(self) -> None:
        """Drop staged files and remove the folders this object created, if still empty."""
        self.files = {}
        for d in reversed(self._created):
            try:
                os.rmdir(d)
            except OSError:
                break
        self._created = []


def save_files(save_trajectories: "str | TrajectoryDir | None", files: dict[str, str]) -> None:
    """Save ``files`` (name -> CSV text) of an experiment's ``rows()``.

    ``None``: nothing is saved; a :class:`TrajectoryDir` (the CLI's): the files are
    staged and the caller commits; a folder name: a :class:`TrajectoryDir` is opened and
    committed at once.
    """
    if save_trajectories is None:
        return
    own = not isinstance(save_trajectories, TrajectoryDir)
    out = TrajectoryDir(save_trajectories) if own else save_trajectories
    for name, text in files.items():
        out.add(name, text)
    if own:
        out.commit()
