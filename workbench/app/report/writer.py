"""Safe report writing.

A report is built in a temporary directory beside the target and moved into place only
when complete; a failure or an interrupt mid-way leaves neither a partial report nor
the temporary directory.  The workbench writes a marker file (:data:`MARKER`, listing
every file of the report) into each report, and ``force`` replaces only such a
directory, and only if it holds nothing else.  It never replaces the working directory
or one of its parents, a symbolic link (or what it points to), a file, or a directory
with other content.  Reports get the user's umask, like any file the user creates.
"""
from __future__ import annotations

import json
import os
import shutil
import tempfile
from contextlib import contextmanager
from pathlib import Path

#: Marker file the workbench writes into every report directory (JSON: writer, files).
MARKER = ".railwb-report"


class ReportPathError(ValueError):
    """The output directory cannot be written, or may not be replaced; says why."""


class ReportExistsError(ReportPathError, FileExistsError):
    """The output directory exists and ``force`` was not given."""


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def _foreign_content(directory: Path) -> str | None:
    """Why ``directory`` is not a report written by the workbench (None if it is one)."""
    marker = directory / MARKER
    if marker.is_symlink() or not marker.is_file():
        return f"it has no {MARKER} marker, so it is not a report written by railwb"
    try:
        manifest = json.loads(marker.read_text())
        listed, dirs = set(manifest["files"]), set(manifest["dirs"])
    except (OSError, ValueError, KeyError, TypeError):
        return f"its {MARKER} marker is unreadable"
    for root, dirs, files in os.walk(directory):
        for name in dirs + files:
            path = Path(root) / name
            rel = path.relative_to(directory).as_posix()
            if path.is_symlink():
                return f"it holds the symbolic link {rel!r}, which railwb did not write"
            if path.is_dir():
                if rel not in dirs:
                    return f"it holds the directory {rel!r}, which railwb did not write"
            elif rel != MARKER and rel not in listed:
                return f"it holds {rel!r}, which railwb did not write"
    return None


def check_target(target, *, force: bool = False) -> Path:
    """The absolute path of ``target`` if a report may be written there, else
    :class:`ReportPathError` (or :class:`ReportExistsError`) saying why.

    The path is made absolute without resolving symbolic links, so that a link given
    as the target is seen (and refused) rather than followed.
    """
    given = os.fspath(target) or "."
    path = Path(os.path.abspath(given))
    cwd = Path.cwd().resolve()
    real = path.resolve()
    if real == cwd or real in cwd.parents:
        raise ReportPathError(f"{given}: is the working directory or one of its parents; a report is "
                              "never written over it (give a new directory, e.g. -o report)")
    if path.is_symlink():
        raise ReportPathError(f"{given}: is a symbolic link (to {os.readlink(path)}); railwb does not "
                              "replace a link or what it points to (give a directory path)")
    if not path.exists():
        return path
    if not path.is_dir():
        raise ReportPathError(f"{given}: exists and is not a directory; railwb does not replace it")
    if not force:
        raise ReportExistsError(f"{given}: already exists (use --force to replace a report written by railwb)")
    why = _foreign_content(path)
    if why:
        raise ReportPathError(f"{given}: not replaced although --force was given: {why}; "
                              "remove it yourself or choose another directory")
    return path


def _write_marker(tmp: Path) -> None:
    entries = sorted(tmp.rglob("*"))
    manifest = {"written_by": "railwb report",
                "dirs": [p.relative_to(tmp).as_posix() for p in entries if p.is_dir()],
                "files": [p.relative_to(tmp).as_posix() for p in entries if p.is_file()]}
    (tmp / MARKER).write_text(json.dumps(manifest, indent=1) + "\n")


@contextmanager
def staged_directory(target, *, force: bool = False):
    """``with staged_directory('report') as tmp: write into tmp`` — moved to ``target``
    (with the marker) only if the block finishes; see the module docstring for what
    ``force`` may replace.  The target is checked before the block runs (so nothing
    is computed for a refused target) and again before the move."""
    given = target
    target = check_target(given, force=force)
    ancestor = next(p for p in target.parents if p.exists())
    if not ancestor.is_dir():
        raise ReportPathError(f"{os.fspath(given)}: cannot write a report there ({ancestor} is a file, "
                              "not a directory)")
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        tmp = Path(tempfile.mkdtemp(prefix=f".{target.name}.tmp-", dir=target.parent))
    except OSError as exc:
        raise ReportPathError(f"{os.fspath(given)}: cannot write a report there "
                              f"({exc.strerror or exc}: {exc.filename or target.parent})") from None
    old = None
    try:
        os.chmod(tmp, 0o777 & ~_umask())
        yield tmp
        _write_marker(tmp)
        check_target(given, force=force)
        if target.exists():
            old = target.with_name(f".{target.name}.old-{os.getpid()}")
            os.replace(target, old)
        os.replace(tmp, target)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        if old is not None and old.exists() and not target.exists():
            os.replace(old, target)                  # put the previous report back
        raise
    finally:
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)
