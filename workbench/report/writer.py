"""Safe report writing: build in a temporary directory beside the target, then move it
into place; an existing report is replaced only with ``force``; a failure (or an
interrupt) mid-way leaves neither a partial report nor the temporary directory."""
from __future__ import annotations

import os
import shutil
import tempfile
from contextlib import contextmanager
from pathlib import Path


class ReportExistsError(FileExistsError):
    pass


@contextmanager
def staged_directory(target, *, force: bool = False):
    """``with staged_directory('report') as tmp: write into tmp`` — moved to ``target``
    only if the block finishes."""
    target = Path(target).resolve()
    if target.exists() and not force:
        raise ReportExistsError(f"{target}: already exists (use --force to replace it)")
    target.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{target.name}.tmp-", dir=target.parent))
    try:
        yield tmp
        old = None
        if target.exists():
            old = target.with_name(f".{target.name}.old-{os.getpid()}")
            os.replace(target, old)
        os.replace(tmp, target)
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
