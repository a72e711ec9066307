"""Exclusive ROS_DOMAIN_ID allocation for parallel test and bench processes.

A domain id is taken by holding an flock on /tmp/flexarm-domains/<id>.lock for the life of the
process, so concurrent test runs on one machine never share a DDS domain.
"""
from __future__ import annotations

import fcntl
import os
from pathlib import Path

LOCK_DIR = Path(os.environ.get('FLEXARM_DOMAIN_LOCK_DIR', '/tmp/flexarm-domains'))
FIRST, LAST = 1, 101  # valid on Linux with the default port mapping
_held: dict[int, int] = {}


def acquire_domain_id() -> int:
    """Take a free domain id (held until the process exits or release_domain_id)."""
    LOCK_DIR.mkdir(parents=True, exist_ok=True)
    start = FIRST + os.getpid() % (LAST - FIRST + 1)
    for k in range(LAST - FIRST + 1):
        did = FIRST + (start - FIRST + k) % (LAST - FIRST + 1)
        if did in _held:
            continue
        fd = os.open(LOCK_DIR / f'{did}.lock', os.O_CREAT | os.O_RDWR, 0o666)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            os.close(fd)
            continue
        _held[did] = fd
        return did
    raise RuntimeError(f'no free ROS_DOMAIN_ID in [{FIRST}, {LAST}]')


def release_domain_id(did: int) -> None:
    """Give a domain id back."""
    fd = _held.pop(did, None)
    if fd is not None:
        os.close(fd)
