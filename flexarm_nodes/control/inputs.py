"""Bookkeeping for command inputs of the cascade nodes (ROS-free): counts of ignored
messages by reason, and the lockstep gate that decides when step k may run.
"""
from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field

from flexarm_msgs_py.errors import (
    LengthMismatchError,
    MalformedMessageError,
    NonFiniteError,
    UnknownJointError,
)


def reason_key(err: Exception) -> str:
    """'nonfinite', 'length', 'unknown_name', 'malformed' or 'invalid' for a rejected
    message."""
    if isinstance(err, NonFiniteError):
        return 'nonfinite'
    if isinstance(err, LengthMismatchError):
        return 'length'
    if isinstance(err, UnknownJointError):
        return 'unknown_name'
    if isinstance(err, MalformedMessageError):
        return 'malformed'
    return 'invalid'


@dataclass
class InputCounters:
    """Accepted/ignored message counts per input, with the last reason."""

    accepted: dict[str, int] = field(default_factory=dict)
    ignored: dict[str, dict[str, int]] = field(default_factory=dict)
    last_reason: dict[str, str] = field(default_factory=dict)

    def ok(self, name: str) -> None:
        self.accepted[name] = self.accepted.get(name, 0) + 1

    def bad(self, name: str, err: Exception) -> str:
        key = reason_key(err)
        per = self.ignored.setdefault(name, {})
        per[key] = per.get(key, 0) + 1
        self.last_reason[name] = str(err)
        return key

    def total_ignored(self) -> int:
        return sum(sum(v.values()) for v in self.ignored.values())

    def values(self) -> dict[str, str]:
        """Flat key/value pairs for a status message."""
        out = {f'{k}_accepted': str(v) for k, v in self.accepted.items()}
        for name, per in self.ignored.items():
            for key, n in per.items():
                out[f'{name}_ignored_{key}'] = str(n)
        for name, why in self.last_reason.items():
            out[f'{name}_last_rejection'] = why
        return out


class StampGate:
    """Step k (trigger stamp t_k) may run when each required input has delivered a message
    stamped at least its required stamp. Stamps are integer nanoseconds."""

    def __init__(self) -> None:
        self.latest: dict[str, int] = {}

    def arrived(self, name: str, stamp_ns: int) -> None:
        if stamp_ns > self.latest.get(name, -1):
            self.latest[name] = stamp_ns

    def ready(self, needs: Iterable[tuple[str, int]]) -> bool:
        return all(self.latest.get(n, -1) >= s for n, s in needs)
