"""Where the project's shared measured data are (never copied into the repository)."""

from __future__ import annotations

from pathlib import Path

#: Where the development machines mount the shared data when it is not beside the checkout.
MOUNTED = Path("/work/shared/data")


def shared_data(repo_root: Path, *parts: str) -> Path:
    """The file ``parts`` of the shared data: in ``../shared/data`` beside the checkout
    ``repo_root`` if it is there, else under :data:`MOUNTED`, else the first (for the
    caller's "not found" message)."""
    beside = Path(repo_root).resolve().parent / "shared" / "data"
    for base in (beside, MOUNTED):
        if base.joinpath(*parts).exists():
            return base.joinpath(*parts)
    return beside.joinpath(*parts)
