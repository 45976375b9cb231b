"""Atomic file writing, usable by every layer (it imports only ``lightgrasp.errors``).

A reader never sees a half-written file: the content goes to a temporary file in the
same directory, is flushed and fsynced, then renamed over the target with
:func:`os.replace` (atomic on POSIX and Windows within one file system). If the writer
raises, the temporary file is removed and the previous target, if any, is untouched.

    with atomic_writer(out_dir / "results.csv", newline="") as f:
        csv.writer(f).writerows(rows)
    atomic_write_text(out_dir / "results.md", text)
"""

from __future__ import annotations

import hashlib
import os
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager, suppress
from pathlib import Path
from typing import IO, Any

from lightgrasp.errors import InputError

_DEFAULT_MODE = 0o644


@contextmanager
def atomic_writer(
    path: str | os.PathLike[str],
    mode: str = "w",
    *,
    encoding: str | None = "utf-8",
    newline: str | None = None,
) -> Iterator[IO[Any]]:
    """Open a temporary file beside ``path``; on clean exit it replaces ``path``.

    ``mode`` is ``"w"`` (text) or ``"wb"`` (bytes). Parent directories are created.
    The new file keeps the permissions of the file it replaces (0o644 when new).
    """
    if mode not in ("w", "wb"):
        raise InputError(f"atomic_writer mode must be 'w' or 'wb', got {mode!r}")
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    try:
        perms = target.stat().st_mode & 0o7777
    except FileNotFoundError:
        perms = _DEFAULT_MODE
    fd, tmp_name = tempfile.mkstemp(dir=target.parent, prefix=f".{target.name}.", suffix=".tmp")
    try:
        os.fchmod(fd, perms)
        if mode == "wb":
            handle: IO[Any] = os.fdopen(fd, "wb")
        else:
            handle = os.fdopen(fd, "w", encoding=encoding, newline=newline)
        with handle:
            yield handle
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp_name, target)
    except BaseException:
        with suppress(FileNotFoundError):
            os.unlink(tmp_name)
        raise


def atomic_write_text(path: str | os.PathLike[str], text: str, *, encoding: str = "utf-8") -> Path:
    """Write ``text`` to ``path`` atomically; returns the path."""
    with atomic_writer(path, "w", encoding=encoding) as f:
        f.write(text)
    return Path(path)


def atomic_write_bytes(path: str | os.PathLike[str], data: bytes) -> Path:
    """Write ``data`` to ``path`` atomically; returns the path."""
    with atomic_writer(path, "wb") as f:
        f.write(data)
    return Path(path)


def user_cache_dir(name: str) -> Path:
    """``~/.cache/lightgrasp/NAME`` (``$XDG_CACHE_HOME`` instead of ``~/.cache``): where
    the project keeps what it can rebuild (rendered perf frames, TensorRT engines, the
    precision timings). Not created here."""
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "lightgrasp" / name


def sha256_file(path: str | os.PathLike[str]) -> str:
    """Hex SHA-256 of a file's bytes (config hashes in benchmark metadata)."""
    digest = hashlib.sha256()
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 16), b""):
            digest.update(chunk)
    return digest.hexdigest()


def portable_path(path: str | os.PathLike[str], start: str | os.PathLike[str] | None = None) -> str:
    """``path`` as written into records that others read (model cards, dataset.json):
    relative to ``start`` (default the working directory) when inside it, ``~/...``
    under the home folder, else relative to ``start`` - never this machine's absolute
    path."""
    p = Path(os.path.abspath(path))
    base = Path(os.path.abspath(start if start is not None else os.getcwd()))
    if p == base or base in p.parents:
        return p.relative_to(base).as_posix() or "."
    home = Path(os.path.expanduser("~"))
    if home != Path("/") and home in p.parents:
        return "~/" + p.relative_to(home).as_posix()
    return Path(os.path.relpath(p, base)).as_posix()
