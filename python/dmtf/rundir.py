"""Output folders that never overwrite an earlier run or report.

A second ``bash scripts/train.sh`` (or ``dmtf.evaluate`` on a run that already has its report)
writes next to the earlier results instead of over them: ``runs/cpu-default`` is kept and the new
run goes to ``runs/cpu-default-2``, then ``-3``, and so on.
"""

from __future__ import annotations

from pathlib import Path


def unused_dir(path: Path, *, taken: str | None = None) -> Path:
    """``path`` if it is free, else the first free ``path-2``, ``path-3``, …

    With ``taken`` a folder counts as used only if it holds a file of that name (so an empty or
    half-created folder is reused); without it, any existing path counts as used.
    """

    def used(p: Path) -> bool:
        return (p / taken).exists() if taken is not None else p.exists()

    if not used(path):
        return path
    n = 2
    while used(path.with_name(f"{path.name}-{n}")):
        n += 1
    return path.with_name(f"{path.name}-{n}")
