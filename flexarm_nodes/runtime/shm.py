"""Fast DDS shared-memory segments: remove the ones a run left behind.

A killed process leaves /dev/shm/fastrtps_* (and sem.fastrtps_*) files (docs/architecture.md,
Layers: processes). We only remove segments that appeared after `snapshot()` and that no live
process still maps or holds open, so another run's live segments are never touched.
"""
from __future__ import annotations

import os
from pathlib import Path

SHM = Path('/dev/shm')


def _segments() -> set[str]:
    try:
        return {p.name for p in SHM.iterdir() if 'fastrtps' in p.name}
    except OSError:
        return set()


def snapshot() -> set[str]:
    """Names of the Fast DDS segments present now."""
    return _segments()


def _in_use() -> set[str]:
    used: set[str] = set()
    for pid in os.listdir('/proc'):
        if not pid.isdigit():
            continue
        try:
            with open(f'/proc/{pid}/maps') as fh:
                for line in fh:
                    if '/dev/shm/' in line:
                        used.add(line.rsplit('/', 1)[-1].strip())
            for fd in os.listdir(f'/proc/{pid}/fd'):
                try:
                    target = os.readlink(f'/proc/{pid}/fd/{fd}')
                except OSError:
                    continue
                if target.startswith('/dev/shm/'):
                    used.add(target.rsplit('/', 1)[-1])
        except OSError:
            continue
    return used


def cleanup(before: set[str]) -> list[str]:
    """Remove segments created since `before` that no live process uses; return their names."""
    new = _segments() - before
    if not new:
        return []
    used = _in_use()
    removed = []
    for name in sorted(new - used):
        try:
            (SHM / name).unlink()
            removed.append(name)
        except OSError:
            pass
    return removed
