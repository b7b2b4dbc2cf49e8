"""Run folders that never look complete while they are half written.

A run writes into ``<root>/<name>.partial/``. On a normal exit of the ``with`` block the folder
is renamed to ``<root>/<name>``; on an exception it stays ``.partial`` and holds ``FAILED.txt``
with the traceback. Every file is written atomically: a temporary file in the same folder, then
:func:`os.replace`, so a reader never sees a truncated file.

    with RunDir.create(root="runs", name="demo") as run:
        run.write_json("results.json", results)
        run.savefig(fig, "fig7_response_tdc.png")
    # now runs/demo/ exists and is complete
"""

from __future__ import annotations

import datetime as _dt
import json
import math
import os
import shutil
import tempfile
import traceback
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from types import TracebackType
from typing import IO, Any

import numpy as np

from tdcflc.errors import ParameterError

PARTIAL_SUFFIX = ".partial"
FAILED_FILE = "FAILED.txt"


def utc_timestamp() -> str:
    """A folder-safe UTC timestamp, e.g. ``20261212T140501Z``."""
    return _dt.datetime.now(_dt.UTC).strftime("%Y%m%dT%H%M%SZ")


def _check_name(name: str) -> str:
    if not isinstance(name, str) or not name or name in (".", ".."):
        raise ParameterError(f"run name must be a non-empty folder name, got {name!r}")
    if "/" in name or "\\" in name or "\0" in name:
        raise ParameterError(
            f"run name must be a plain folder name without separators, got {name!r}"
        )
    if name.endswith(PARTIAL_SUFFIX):
        raise ParameterError(f"run name must not end with {PARTIAL_SUFFIX!r}, got {name!r}")
    return name


def _json_ready(obj: Any) -> Any:
    """Plain JSON types from numpy scalars/arrays and paths; non-finite floats become null."""
    if isinstance(obj, dict):
        return {str(k): _json_ready(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_json_ready(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return _json_ready(obj.tolist())
    if isinstance(obj, (bool, np.bool_)):
        return bool(obj)
    if isinstance(obj, (int, np.integer)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        v = float(obj)
        return v if math.isfinite(v) else None
    if isinstance(obj, Path):
        return str(obj)
    if obj is None or isinstance(obj, str):
        return obj
    raise ParameterError(
        f"cannot write {type(obj).__name__} {obj!r} as JSON; valid: dict, list, tuple, str, int, "
        "float, bool, None, numpy scalars and arrays, pathlib.Path"
    )


def to_json_text(obj: Any) -> str:
    """``obj`` as indented JSON text (numpy types converted, NaN and inf written as null)."""
    return json.dumps(_json_ready(obj), indent=2, allow_nan=False) + "\n"


def _mkstemp_beside(target: Path) -> tuple[int, str]:
    """A temporary file beside ``target`` with its suffix, readable like a normal file (0644)."""
    fd, tmp = tempfile.mkstemp(dir=target.parent, prefix=f".{target.stem}.", suffix=target.suffix)
    os.chmod(tmp, 0o644)
    return fd, tmp


@contextmanager
def atomic_open(path: str | os.PathLike[str], mode: str = "w") -> Iterator[IO[Any]]:
    """Open a temporary file beside ``path``; on success it replaces ``path`` in one step.

    The temporary file keeps the suffix of ``path`` (writers that infer the format from the
    name still work). On an exception it is removed and ``path`` is left untouched.
    """
    if mode not in ("w", "wb"):
        raise ParameterError(f"atomic_open mode must be 'w' or 'wb', got {mode!r}")
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = _mkstemp_beside(target)
    try:
        with os.fdopen(fd, mode) as f:
            yield f
        os.replace(tmp, target)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def atomic_write_with(path: str | os.PathLike[str], writer: Callable[[Path], None]) -> Path:
    """Call ``writer(tmp_path)`` on a temporary path beside ``path``, then move it into place.

    For writers that want a file name rather than an open file (ffmpeg, Pillow, matplotlib).
    """
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = _mkstemp_beside(target)
    os.close(fd)
    try:
        writer(Path(tmp))
        os.replace(tmp, target)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return target


class RunDir:
    """A run folder: ``<root>/<name>.partial/`` while running, ``<root>/<name>/`` when complete.

    Make one with :meth:`create` and use it as a context manager. ``path`` is where files go
    during the run; ``final_path`` is where the folder ends up.
    """

    def __init__(self, *, root: Path, name: str, overwrite: bool) -> None:
        self.root = root
        self.name = name
        self.overwrite = overwrite
        self.final_path = root / name
        self.path = root / f"{name}{PARTIAL_SUFFIX}"
        self.completed = False

    @classmethod
    def create(
        cls,
        root: str | os.PathLike[str] = "runs",
        name: str | None = None,
        overwrite: bool = False,
    ) -> RunDir:
        """Make ``<root>/<name or UTC timestamp>.partial/`` and return the run.

        Raises :class:`ParameterError` naming the path if ``<root>/<name>`` exists and
        ``overwrite`` is false, or if a ``.partial`` folder of that name is already there (a
        failed or concurrent run; remove it or pass ``overwrite=True``). With ``overwrite`` the
        old complete folder is replaced only when this run ends successfully.
        """
        root_path = Path(root)
        if root_path.exists() and not root_path.is_dir():
            raise ParameterError(f"run root {str(root_path)!r} exists and is not a folder")
        auto = name is None
        base = utc_timestamp() if auto else _check_name(name)
        root_path.mkdir(parents=True, exist_ok=True)
        candidate = base
        for k in range(2, 1000):
            run = cls(root=root_path, name=candidate, overwrite=overwrite)
            if auto and (run.final_path.exists() or run.path.exists()):
                candidate = f"{base}-{k}"  # two runs started in the same second
                continue
            break
        if run.final_path.exists() and not overwrite:
            raise ParameterError(
                f"run folder {str(run.final_path)!r} already exists; choose another name or pass "
                "overwrite=True (it is then replaced when the new run completes)"
            )
        if run.path.exists():
            if not overwrite:
                raise ParameterError(
                    f"unfinished run folder {str(run.path)!r} already exists (a failed or running "
                    "run); remove it or pass overwrite=True"
                )
            shutil.rmtree(run.path)
        try:
            run.path.mkdir()  # atomic: of two runs racing for one name, one gets it
        except FileExistsError:
            raise ParameterError(
                f"unfinished run folder {str(run.path)!r} was just created by another run; "
                "choose another name"
            ) from None
        return run

    # -- context manager ---------------------------------------------------------------------
    def __enter__(self) -> RunDir:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> bool:
        if exc_type is None:
            self._finish()
        else:
            text = "".join(traceback.format_exception(exc_type, exc, tb))
            self.write_text(FAILED_FILE, f"run {self.name!r} failed at {utc_timestamp()}\n\n{text}")
        return False  # never swallow the exception

    def _finish(self) -> None:
        old: Path | None = None
        if self.final_path.exists():
            if not self.overwrite:
                msg = (
                    f"run folder {str(self.final_path)!r} appeared while this run was writing; "
                    f"the results stay in {str(self.path)!r}"
                )
                self.write_text(FAILED_FILE, msg + "\n")
                raise ParameterError(msg)
            old = self.root / f".{self.name}.replaced-{utc_timestamp()}-{os.getpid()}"
            os.replace(self.final_path, old)
        os.replace(self.path, self.final_path)
        self.path = self.final_path
        self.completed = True
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)

    # -- writing -------------------------------------------------------------------------------
    def file(self, name: str | os.PathLike[str]) -> Path:
        """The path of ``name`` inside the run folder (relative, no ``..``; sub-folders allowed)."""
        rel = Path(name)
        if rel.is_absolute() or not rel.parts or ".." in rel.parts:
            raise ParameterError(
                f"file name {str(name)!r} must be a relative path inside the run folder, "
                "without '..'"
            )
        return self.path / rel

    def write_text(self, name: str | os.PathLike[str], text: str) -> Path:
        """Write ``text`` (UTF-8) to ``name`` atomically; return its path."""
        target = self.file(name)
        with atomic_open(target, "w") as f:
            f.write(text)
        return target

    def write_json(self, name: str | os.PathLike[str], obj: Any) -> Path:
        """Write ``obj`` as indented JSON atomically (numpy types converted, NaN/inf as null)."""
        return self.write_text(name, to_json_text(obj))

    def savefig(self, fig: Any, name: str | os.PathLike[str], *, dpi: int = 150) -> Path:
        """Save a matplotlib Figure to ``name`` atomically at ``dpi`` (format from the suffix)."""
        from tdcflc.report.style import save_figure

        return save_figure(fig, self.file(name), dpi=dpi)

    def __repr__(self) -> str:
        state = "complete" if self.completed else "partial"
        return f"RunDir({str(self.path)!r}, {state})"
