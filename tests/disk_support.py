"""A small real filesystem that fills up: a tmpfs mounted for one test (root only; the test is
skipped where mounting is not allowed), so that writers meet a real ENOSPC."""

from __future__ import annotations

import contextlib
import os
import subprocess
from pathlib import Path

import pytest


@contextlib.contextmanager
def small_disk(folder: Path, size_bytes: int):
    """Mount a tmpfs of `size_bytes` (rounded up to pages) on `folder` (made if needed) for the
    block; skip the test where it cannot be mounted."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    if os.geteuid() != 0:
        pytest.skip("mounting a small tmpfs needs root")
    size_kib = max(4, -(-size_bytes // 4096) * 4)
    done = subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size_kib}k", "tmpfs",
                           str(folder)], capture_output=True, text=True)
    if done.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs here: {done.stderr.strip()}")
    try:
        yield folder
    finally:
        subprocess.run(["umount", "-l", str(folder)], capture_output=True)


def filled(folder: Path, leave_bytes: int) -> None:
    """Fill the filesystem of `folder` so that about `leave_bytes` stay free."""
    stat = os.statvfs(folder)
    free = stat.f_bavail * stat.f_frsize
    if free > leave_bytes:
        (Path(folder) / "ballast").write_bytes(b"\0" * (free - leave_bytes))
