"""The timeline of a scenario run: timed goals and disturbance pulses, in order."""
from __future__ import annotations

from dataclasses import dataclass

from flexarm_nodes.scenarios.schema import Scenario, TimedDisturbance, TimedGoal


@dataclass(frozen=True)
class Event:
    at: float  # wall seconds after the nodes were started
    what: TimedGoal | TimedDisturbance


def timeline(scenario: Scenario) -> list[Event]:
    """Goals and disturbances sorted by time (stable: file order for equal times)."""
    events = [Event(g.at, g) for g in scenario.goals]
    events += [Event(d.at, d) for d in scenario.disturbances]
    return sorted(events, key=lambda e: e.at)


def due(events: list[Event], elapsed: float) -> tuple[list[Event], list[Event]]:
    """(events due at `elapsed` seconds, the rest)."""
    return [e for e in events if e.at <= elapsed], [e for e in events if e.at > elapsed]
