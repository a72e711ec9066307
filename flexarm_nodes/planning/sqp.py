"""Real-time SQP for the [EAMPC] NLP on a banded transcription (``solver='sqp'``).

Same NLP as :mod:`flexarm_nodes.planning.formulation` (decision variables x_0..x_K, u_0..u_{K−1},
Euler dynamics, box/rate constraints, x_0 = q, cost Σ uᵀRu + c_Q(α + βc_C), L1 terminal or
none). The dynamics x_{k+1} = x_k + Δt u_k are linear and invertible in u, so they are used
exactly to express u_k = (x_{k+1} − x_k)/Δt (x_0 = q): the remaining unknowns are
y = (x_1..x_K, s) per joint, and every constraint is a short stencil over one joint:

    x_min ≤ x_k ≤ x_max                                      (3)
    |x_{k+1} − x_k|/Δt ≤ u_max                               (3)
    |x_{k+1} − 2x_k + x_{k−1}|/Δt² ≤ a_max, x_{−1} = q − Δt u_{−1}   (6)
    x_K − x_f ≤ s,  x_f − x_K ≤ s                            (L1 terminal)

The Hessian of Σ uᵀRu is a per-joint second-difference band; c(x_k) = c_Q(x_k)(α + βc_C(x_k))
adds one N×N block per stage (its exact Hessian with negative eigenvalues clipped to 0, so
every QP is convex; the negative curvature of c_C at the saddle q2 = −π/2 is therefore left
to the gradient and to the cold-start tie-break). Each SQP iteration solves the QP with
:class:`~flexarm_nodes.planning.banded_qp.BandedQp` (banded Cholesky, no loop over stages).
Warm-started from the shifted previous plan, a closed-loop sample needs one or two SQP
iterations (real-time iteration, Diehl et al. 2005, continued until the step is small).
"""
from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from flexarm_nodes.planning import banded_ipm
from flexarm_nodes.planning.banded_qp import BandedQp
from flexarm_nodes.planning.settings import MpcSettings

#: SQP stops when the largest change of any x_k is below this [rad]
STEP_TOL = 1e-4
#: SQP iteration limit; a warm (real-time) sample stops after its first iteration unless
#: that step moved some x_k by more than WARM_STEP_LIMIT [rad] (e.g. after a new goal)
COLD_ITERATIONS = 10
WARM_STEP_LIMIT = 0.1
#: a QP that hit its iteration limit is used only if its rows are violated by less than this
FEAS_TOL = 1e-4
#: QP tolerance (residuals and complementarity) and interior-point iteration limit
QP_TOL = 1e-6
QP_MAX_ITER = 40
#: warm start: slacks and multipliers are floored at sqrt(WARM_MU)
WARM_MU = 1e-6


def supported(settings: MpcSettings) -> bool:
    """The banded transcription covers terminal 'l1'/'none' without clearance spheres; the
    kernel needs numba (without it, plain Python would be far too slow for real time)."""
    return (banded_ipm.HAVE_NUMBA and settings.terminal in ('l1', 'none')
            and not settings.clearance)


@dataclass
class SqpResult:
    status: str          # 'ok' (last QP converged), 'max_iter' (QP iteration limit), 'failed'
    x: np.ndarray        # (K+1, n)
    u: np.ndarray        # (K, n)
    cost: float
    iterations: int      # SQP iterations
    qp_iterations: int
    converged: bool
    message: str


class BandedSqp:
    """Build once per settings and c_C; ``solve`` per sample."""

    def __init__(self, settings: MpcSettings, c_C: ca.Function | None) -> None:
        s = settings
        self.s = s
        n, K, dt = s.n, s.horizon, s.dt
        self.n, self.K, self.dt = n, K, dt
        self.l1 = s.terminal == 'l1'
        L = K + (1 if self.l1 else 0)
        self.L = L
        rows, lo, hi, cq, cu, cf = [], [], [], [], [], []
        xlo, xhi = np.asarray(s.x_min), np.asarray(s.x_max)
        umax, amax = np.asarray(s.u_max), np.asarray(s.a_max)
        inf = np.inf

        kind = []

        def row(taps, lower, upper, kq=0.0, ku=0.0, kf=0.0, tag=-1):
            kind.append(tag)
            r = np.zeros(L)
            for i, c in taps:
                r[i] += c
            rows.append(r)
            lo.append(np.broadcast_to(lower, (n,)).astype(float))
            hi.append(np.broadcast_to(upper, (n,)).astype(float))
            cq.append(kq)
            cu.append(ku)
            cf.append(kf)

        # y index of x_k is k−1 (k = 1..K); constants: row value = G y + kq q + ku u_prev + kf x_f
        for k in range(1, K + 1):
            row([(k - 1, 1.0)], xlo, xhi, tag=0)
        vel_rows = []
        for k in range(K):                       # u_k = (x_{k+1} − x_k)/dt
            taps = [(k, 1.0 / dt)] + ([(k - 1, -1.0 / dt)] if k >= 1 else [])
            vel_rows.append(len(rows))
            row(taps, -umax, umax, kq=-1.0 / dt if k == 0 else 0.0, tag=1)
        for k in range(K):                       # (u_k − u_{k−1})/dt
            taps = [(k, 1.0 / dt ** 2)]
            kq = ku = 0.0
            if k >= 1:
                taps.append((k - 1, -2.0 / dt ** 2))
            else:
                kq, ku = -1.0 / dt ** 2, -1.0 / dt
            if k >= 2:
                taps.append((k - 2, 1.0 / dt ** 2))
            elif k == 1:
                kq = 1.0 / dt ** 2
            row(taps, -amax, amax, kq=kq, ku=ku, tag=2)
        if self.l1:
            row([(K - 1, 1.0), (K, -1.0)], -inf, 0.0, kf=-1.0)
            row([(K - 1, 1.0), (K, 1.0)], 0.0, inf, kf=-1.0)
        Gc = np.array(rows)
        lo, hi = np.array(lo), np.array(hi)
        cq, cu, cf = np.array(cq), np.array(cu), np.array(cf)
        # one-sided rows: G y ≤ h
        up = np.all(np.isfinite(hi), axis=1)
        dn = np.all(np.isfinite(lo), axis=1)
        self._sel_up, self._sel_dn = np.flatnonzero(up), np.flatnonzero(dn)
        # positions in h of the box rows of x_1..x_K (Gc rows 0..K−1, both sides finite)
        self._box_up = np.arange(K)
        self._box_dn = self._sel_up.size + np.arange(K)
        G = np.vstack([Gc[up], -Gc[dn]])
        # one-sided bounds h = h0 − (c_q ⊗ q + c_u ⊗ u_prev + c_f ⊗ x_f)
        self._h0 = np.vstack([hi[up], -lo[dn]])
        self._hq, self._hu, self._hf = (np.concatenate([c[up], -c[dn]]) for c in (cq, cu, cf))
        # warm start of the multipliers: row of stage k takes the old row of stage k + 1
        tags = np.concatenate([np.asarray(kind)[up], np.asarray(kind)[dn] + 10])
        shift = np.arange(tags.size)
        nxt = np.flatnonzero((tags[1:] == tags[:-1]) & (np.asarray(kind)[0] >= 0) & (tags[1:] >= 0)
                             & (tags[1:] % 10 != 9)) if tags.size > 1 else np.zeros(0, int)
        shift[nxt] = nxt + 1
        self._shift = shift
        self._lam: np.ndarray | None = None
        self.qp = BandedQp(G, n, band=2)
        T = int(max(np.count_nonzero(r) for r in G))
        self._idx = -np.ones((G.shape[0], T), dtype=np.int64)
        self._coef = np.zeros((G.shape[0], T))
        for r, grow in enumerate(G):
            nz = np.flatnonzero(grow)
            self._idx[r, :nz.size] = nz
            self._coef[r, :nz.size] = grow[nz]
        # constant part of M: Σ_k u_kᵀ R u_k → 2 G_velᵀ R G_vel (per joint weights)
        Gv = Gc[vel_rows]
        # u = Gv y + Gv_q ⊗ q: the linear term 2 Gvᵀ R (Gv_q ⊗ q) of Σ uᵀRu = g_q ⊗ (2 R q)
        self._g_q = Gv.T @ cq[vel_rows]
        R = np.asarray(s.R)
        helper = BandedQp(Gv, n, band=2)
        abR = helper.zero_band()
        helper.add_stage_band(abR, helper.B @ np.tile(2.0 * R, (K, 1)))
        u = helper.u
        self._lbR = np.zeros_like(abR)   # lower band storage lb[d, a] = M[a + d, a]
        for d in range(u + 1):
            self._lbR[d, :abR.shape[1] - d] = abR[u - d, d:]
        self._R = R
        self._w_lin = np.zeros((L, n))
        if self.l1:
            self._w_lin[K] = s.terminal_weight
        # stage derivatives of c(x) = c_Q(x)(α + β c_C(x)) at x_1..x_{K−1}
        x = ca.SX.sym('x', n)
        xf = ca.SX.sym('xf', n)
        beta = ca.SX.sym('beta')
        e = x - xf
        cQ = ca.dot(ca.DM(s.Q) * e, e)
        cC = c_C(x) if c_C is not None else 0
        c = cQ * (s.alpha + beta * cC)
        H, grad = ca.hessian(c, x)
        stage = ca.Function('stage', [x, xf, beta], [c, grad, H])
        # one flat call per SQP iteration into pre-bound NumPy buffers (no DM conversion):
        # in (x_1..x_{K−1}, x_f, β), out (∇c stage-major, ∇²c column-major per stage)
        self._stages = K - 1
        z = ca.SX.sym('z', n * (K - 1))
        _, Gs, Hs = stage.map(K - 1)(ca.reshape(z, n, K - 1), xf, beta) if K > 1 else \
            (None, ca.SX(0, 1), ca.SX(0, 1))
        flat = ca.Function('derivs', [ca.vertcat(z, xf, beta)],
                           [ca.densify(ca.vertcat(ca.vec(Gs), ca.vec(Hs)))])
        self._d_in = np.zeros(flat.nnz_in(0))
        self._d_out = np.zeros(flat.nnz_out(0))
        self._d_buf, self._d_eval = flat.buffer()
        self._d_buf.set_arg(0, memoryview(self._d_in))
        self._d_buf.set_res(0, memoryview(self._d_out))
        self._d_fun = flat
        self._cost_vec = ca.Function('c', [x, xf, beta], [c]).map(K)

    # ------------------------------------------------------------------ solve
    def forget(self) -> None:
        """Drop the multiplier warm start."""
        self._lam = None

    def warm_up(self) -> None:
        """Compile the QP kernel now (numba, cached on disk) rather than at the first sample."""
        n, K = self.n, self.K
        q = 0.5 * (np.asarray(self.s.x_min) + np.asarray(self.s.x_max))
        self.solve(q, np.zeros(n), q, 0.0, np.repeat(q[None, :], K + 1, axis=0))
        self.forget()

    def solve(self, q: np.ndarray, u_prev: np.ndarray, xf: np.ndarray, beta: float,
              x_guess: np.ndarray, warm: bool = False,
              box: tuple[np.ndarray, np.ndarray] | None = None) -> SqpResult:
        """SQP from the guess x_guess (K+1, n) (row 0 is replaced by q): from a cold guess
        until the step is below STEP_TOL (≤ COLD_ITERATIONS); from a warm one (shifted plan,
        shifted multipliers of the previous QP) one iteration, more only while the step
        exceeds WARM_STEP_LIMIT. `box` = (lo, hi), each (K+1, n), replaces the constant box
        of x_1..x_K for this sample (the relaxed box of
        :func:`flexarm_nodes.planning.recovery.relaxed_box`)."""
        tol = QP_TOL
        mu0 = WARM_MU if warm else 1.0
        max_sqp = COLD_ITERATIONS
        n, K = self.n, self.K
        h = self._h0 - (np.outer(self._hq, q) + np.outer(self._hu, u_prev)
                        + np.outer(self._hf, xf))
        if box is not None:
            h[self._box_up] = box[1][1:]
            h[self._box_dn] = -box[0][1:]
        g_base = np.outer(self._g_q, 2.0 * self._R * q) + self._w_lin
        y = np.zeros((self.L, n))
        y[:K] = x_guess[1:]
        if self.l1:
            y[K] = np.abs(x_guess[-1] - xf) + 1e-3
        nz = n * self._stages
        self._d_in[nz:nz + n] = xf
        self._d_in[-1] = beta
        qp_its = 0
        converged = False
        qp_ok = False
        step = float('inf')
        it = 0
        for it in range(1, max_sqp + 1):
            self._d_in[:nz] = y[:self._stages].reshape(-1)
            self._d_eval()
            lb, g = banded_ipm.assemble(self._lbR, self._d_out, y, g_base, self._stages)
            lam0 = self._lam if (warm and self._lam is not None) else np.zeros((0, 0))
            v, lam_qp, _, qits, status = banded_ipm.ipm(lb, g, h, y, self._idx, self._coef,
                                                        tol, QP_MAX_ITER, mu0, lam0)
            self._lam = lam_qp[self._shift] if status == 0 else None
            qp_its += qits
            if status == 2 or not np.all(np.isfinite(v)):
                self._lam = None
                return self._result('failed', q, y, it, qp_its, False, 'QP factorisation failed')
            if status == 1:
                viol = np.empty_like(h)
                banded_ipm._gv(self._idx, self._coef, v, viol)
                worst = float(np.max(viol - h))
                if worst > FEAS_TOL:
                    self._lam = None
                    return self._result('failed', q, y, it, qp_its, False,
                                        f'QP not converged, rows violated by {worst:.1e}')
            step = float(np.max(np.abs(v[:K] - y[:K])))
            y = v
            qp_ok = status == 0
            if step < STEP_TOL:
                converged = qp_ok
                break
            if warm and step <= WARM_STEP_LIMIT:
                break
        message = ('converged' if converged else
                   f'{it} SQP iteration(s), step {step:.1e} rad')
        return self._result('ok' if qp_ok else 'max_iter', q, y, it, qp_its, converged,
                            message)

    def _result(self, status, q, y, it, qp_its, converged, message) -> SqpResult:
        K, dt = self.K, self.dt
        x = np.vstack([q[None, :], y[:K]])
        u = np.diff(x, axis=0) / dt
        return SqpResult(status, x, u, float('nan'), it, qp_its, converged, message)

    def cost(self, x: np.ndarray, u: np.ndarray, xf: np.ndarray, beta: float) -> float:
        """J of the NLP at (x, u) with the L1 terminal (for reporting)."""
        c = np.array(self._cost_vec(ca.DM(x[:-1].T), ca.DM(xf), ca.DM(beta))).sum()
        J = c + float(np.sum(self._R * u * u))
        if self.l1:
            J += self.s.terminal_weight * float(np.sum(np.abs(x[-1] - xf)))
        return float(J)
