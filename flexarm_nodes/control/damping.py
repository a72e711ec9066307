"""The vibration-damping law interface and the `off` law (docs/architecture.md, Algorithms).

A law maps the measurements of step k to the damping velocity ξ_k (added to μ in
velocity_controller, one entry per joint) and/or PZT voltages V_k; `step` takes t and dt.
"""
from __future__ import annotations

import abc
from dataclasses import dataclass

import numpy as np

LAWS = ('off', 'strain_feedback', 'pzt_velocity', 'lqr_hybrid')


@dataclass(frozen=True)
class DampingInput:
    """What a law may use at step k: measured strain [µε] (gauge order), the estimator's
    modal state x̂ = [p; ṗ] and disturbance f̂ [N·m], the joint positions q [rad]."""

    strain: np.ndarray | None = None
    modal_state: np.ndarray | None = None
    disturbance: np.ndarray | None = None
    joints: np.ndarray | None = None


@dataclass(frozen=True)
class DampingOutput:
    """ξ [rad/s] per joint and V [V] per PZT (empty arrays when the law drives neither)."""

    xi: np.ndarray
    pzt: np.ndarray


class DampingLaw(abc.ABC):
    """Base class: `uses_xi` / `uses_pzt` say which outputs the law drives; `trigger` is the
    input that triggers it ('strain' or 'estimate')."""

    name = 'base'
    trigger = 'strain'
    uses_xi = False
    uses_pzt = False

    def __init__(self, n_joints: int, n_pzt: int) -> None:
        self.n_joints, self.n_pzt = int(n_joints), int(n_pzt)
        #: steps whose PZT voltage was clipped at the limit (laws that drive PZTs count them)
        self.saturated_steps = 0

    def reset(self) -> None:  # noqa: B027 - optional hook
        """Forget filter states."""

    @abc.abstractmethod
    def step(self, t: float, dt: float, inp: DampingInput) -> DampingOutput:
        """Outputs for step k at time t [s], sample interval dt [s]."""

    def zero(self) -> DampingOutput:
        return DampingOutput(np.zeros(self.n_joints), np.zeros(self.n_pzt))


class OffLaw(DampingLaw):
    """No damping: ξ = 0, V = 0 (the baseline)."""

    name = 'off'
    uses_xi = True

    def step(self, t: float, dt: float, inp: DampingInput) -> DampingOutput:
        return self.zero()
