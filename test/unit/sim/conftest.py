"""A small exactly-integrated plant for testing the simulation core against closed forms.

Hub inertia J (joint 'hub') carrying one elastic mode η (unit modal mass, frequency f_n,
damping ratio ζ) with inertial coupling c:  [[J, c], [c, 1]] z̈ + diag(0, 2ζω) ż
+ diag(0, ω²) z = [τ + M_z; 0],  strain = s·η [µε].  c = 0 decouples the hub (rigid body:
q = τ t² / 2J). Wrench torque z-component on link 'link' acts on the hub.
"""
from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg

from flexarm_nodes.models.linear import LinearModel
from flexarm_nodes.models.plant import Plant
from flexarm_nodes.models.sensors import ChannelSpec


class ToyPlant(Plant):
    def __init__(self, J=0.5, c=0.0, fn=4.0, zeta=0.0, s=100.0, torque_limit=2.0,
                 gauge_noise=0.0):
        super().__init__()
        self.name = 'toy'
        self.joint_names = ('hub',)
        self.gauge_names = ('g1',)
        self.pzt_names = ('pzt',)
        self.link_names = ('link',)
        self.accel_frame = ''
        self.gauge_channels = (ChannelSpec('g1', noise_std=gauge_noise),)
        self.accel_channels = ()
        self.torque_limit = torque_limit
        self.torque_limits = np.array([torque_limit], dtype=float)
        self.position_limits = np.array([[-np.inf, np.inf]])
        self.velocity_limits = np.array([np.inf])
        self.internal_step = 5e-4
        self.n_report = 1
        w = 2 * np.pi * fn
        self.M = np.array([[J, c], [c, 1.0]])
        self.D = np.diag([0.0, 2 * zeta * w])
        self.K = np.diag([0.0, w * w])
        self.B = np.array([[1.0, 0.0], [0.0, 0.01]])
        self.s = s
        Mi = np.linalg.inv(self.M)
        self.A = np.block([[np.zeros((2, 2)), np.eye(2)], [-Mi @ self.K, -Mi @ self.D]])
        self.Bc = np.vstack([np.zeros((2, 2)), Mi @ self.B])
        self._cache = {}
        self.steps = 0
        self.inputs = []
        self.reset()

    def reset(self, q0=None, dq0=None, *, static=True):
        self.x = np.zeros(4)
        if q0 is not None:
            self.x[0] = q0[0]
        if dq0 is not None:
            self.x[2] = dq0[0]
        self.tau = np.zeros(1)
        self.t = 0.0

    def set_elastic_state(self, displacement, velocity=None):
        self.x[1] = displacement[0]
        self.x[3] = 0.0 if velocity is None else velocity[0]

    def step(self, dt, torque, pzt_voltage=None, wrenches=()):
        torque = np.asarray(torque, dtype=float)
        if not np.all(np.isfinite(torque)):
            raise ValueError('non-finite torque reached the model')
        self.tau = np.clip(torque, -self.torque_limit, self.torque_limit)
        v = np.zeros(1) if pzt_voltage is None else np.asarray(pzt_voltage, float)
        mz = sum(float(w.torque[2]) for w in wrenches)
        u = np.array([self.tau[0] + mz, v[0]])
        if dt not in self._cache:
            big = np.zeros((6, 6))
            big[:4, :4], big[:4, 4:] = self.A, self.Bc
            E = scipy.linalg.expm(big * dt)
            self._cache[dt] = (E[:4, :4], E[:4, 4:])
        Phi, G = self._cache[dt]
        self.x = Phi @ self.x + G @ u
        self.t += dt
        self.steps += 1
        self.inputs.append((self.tau[0], v[0], mz))

    def joint_positions(self):
        return self.x[:1].copy()

    def joint_velocities(self):
        return self.x[2:3].copy()

    def applied_torque(self):
        return self.tau.copy()

    def strain(self):
        return np.array([self.s * self.x[1]])

    def tip_acceleration(self):
        return np.zeros(3)

    def energy(self):
        z, dz = self.x[:2], self.x[2:]
        return 0.5 * dz @ self.M @ dz + 0.5 * z @ self.K @ z

    def arm_polylines(self, exaggeration=1.0):
        return [np.array([[0, 0, 0], [np.cos(self.x[0]), np.sin(self.x[0]), 0]])]

    def natural_frequencies(self, q=None):
        return np.array([np.sqrt(self.K[1, 1]) / (2 * np.pi)])

    def linearize(self, q=None):
        return LinearModel(np.zeros(1), 1, self.M, self.D, self.K, self.B,
                           np.array([[0.0, self.s]]), np.zeros((3, 2)), np.zeros((3, 2)),
                           ('eta1',), self.gauge_names, self.pzt_names)

    @property
    def elastic_names(self):
        return ('eta1',)


@pytest.fixture
def toy():
    """Factory: toy(J=..., c=..., fn=..., zeta=..., torque_limit=...) -> ToyPlant."""
    return ToyPlant
