"""A toppra constraint for joint torque limits and drive envelopes, built from ONE batched
inverse-dynamics call over all gridpoints.

toppra's own JointTorqueConstraint calls inverse dynamics 3 times per gridpoint; along a path
p(s) the torque is τ = a(s)·s̈ + b(s)·ṡ² + c(s) with
  c = ID(p, 0, 0),  a = ID(p, 0, p') - c,  b = ID(p, p', p'') - c,
so here the 3·(N+1) states are stacked and passed to `inverse_dynamics` once (rows = states).

Rows (toppra's canonical form F·(a u + b x + c) <= g with x = ṡ², u = s̈; F = I, g = 0 here):
- a torque limit T_j:            ±τ_j - T_j <= 0
- a drive envelope E_j = min(T_pk, T_st·(1 - |q̇_j|/ω0)) with |q̇_j| = |p'_j|·√x: the peak rows
  ±τ_j - T_pk <= 0, and the speed–torque line g(x) = T_st·(1 - k√x), k = |p'_j|/ω0, which is
  CONVEX in x: every tangent lies below it, so the tangent at x̂ (one per gridpoint),
      ±τ_j + (T_st·k / (2√x̂))·x - T_st·(1 - k√x̂/2) <= 0,
  is a conservative linear bound, exact at x = x̂. `tangent_x` gives x̂ per gridpoint: the
  caller starts from the speed cap's x and re-solves with the previous solution's x (the previous
  solution then stays feasible, so the duration can only shorten: refinement by iteration).
`scale` (per joint, <= 1) tightens a joint's rows after a verification found the torque between
gridpoints above its limit. The Interpolation discretisation (toppra) also applies every
gridpoint's rows at the end of the interval before it. The coefficients a, b, c are computed once
per path and gridpoints and reused by every re-solve.
"""

from __future__ import annotations

import numpy as np
from toppra.constraint import DiscretizationType
from toppra.constraint.linear_constraint import LinearConstraint, canlinear_colloc_to_interpolate


class TorqueEnvelopeConstraint(LinearConstraint):
    """|τ_j| <= torque_limits_j and |τ_j| <= E_j(|q̇_j|) (module docstring); coefficients cached for checks."""

    def __init__(self, inverse_dynamics, torque_limits, envelope=None, tangent_x=None, scale=None):
        super().__init__()
        self.set_discretization_type(DiscretizationType.Interpolation)
        self.inverse_dynamics = inverse_dynamics
        self.torque_limits = np.asarray(torque_limits, dtype=float)
        self.dof = self.torque_limits.size
        self.envelope = envelope
        self.tangent_x = tangent_x  # (N+1,) x̂ per gridpoint (envelope only)
        self.scale = np.ones(self.dof) if scale is None else np.asarray(scale, float)
        self.identical = True
        self.coefficients = None  # (a, b, c), each (N+1, n), after compute_constraint_params
        self._key = None

    def path_coefficients(self, path, gridpoints):
        """a, b, c of τ = a s̈ + b ṡ² + c and p' at the gridpoints, from one stacked inverse-dynamics call."""
        p, ps, pss = path(gridpoints), path(gridpoints, 1), path(gridpoints, 2)
        m = len(gridpoints)
        zero = np.zeros_like(p)
        tau = np.asarray(self.inverse_dynamics(np.vstack([p, p, p]), np.vstack([zero, zero, ps]),
                                               np.vstack([zero, ps, pss])), dtype=float)
        c = tau[:m]
        return tau[m:2 * m] - c, tau[2 * m:] - c, c, ps

    def compute_constraint_params(self, path, gridpoints, *args, **kwargs):
        key = (id(path), np.asarray(gridpoints).tobytes())
        if key != self._key:
            a, b, c, ps = self.path_coefficients(path, gridpoints)
            self.coefficients, self._ps, self._key = (a, b, c), ps, key
        a, b, c = self.coefficients
        rows_a, rows_b, rows_c = [], [], []
        m = len(gridpoints)

        limited = np.flatnonzero(np.isfinite(self.torque_limits))
        if limited.size:  # every torque-limited joint's pair of rows (+τ_j, -τ_j) at once
            sgn = np.array([1.0, -1.0])
            value = (self.torque_limits[limited] * self.scale[limited])[:, None]
            rows_a.append((a[:, limited, None] * sgn).reshape(m, -1))
            rows_b.append((b[:, limited, None] * sgn + 0.0).reshape(m, -1))
            rows_c.append((c[:, limited, None] * sgn - value).reshape(m, -1))
        env = self.envelope
        driven = np.flatnonzero(env.driven) if env is not None else ()
        if len(driven):  # every driven joint's four rows (peak +, peak -, tangent +, tangent -) at once
            xh = np.maximum(np.asarray(self.tangent_x, dtype=float), 1e-12)
            T_pk, T_st = env.peak_torque[driven] * self.scale[driven], env.stall_torque[driven] * self.scale[driven]
            k = np.abs(self._ps[:, driven]) / env.no_load_speed[driven]
            root = np.sqrt(xh)[:, None]
            slope = T_st * k / (2.0 * root)
            value = T_st * (1.0 - 0.5 * k * root)
            sgn = np.array([1.0, -1.0, 1.0, -1.0])
            zero = np.zeros_like(slope)
            rows_a.append((a[:, driven, None] * sgn).reshape(m, -1))
            rows_b.append((b[:, driven, None] * sgn + np.stack([zero, zero, slope, slope], axis=2)).reshape(m, -1))
            rows_c.append((c[:, driven, None] * sgn - np.stack([np.broadcast_to(T_pk, slope.shape)] * 2 + [value] * 2,
                                                               axis=2)).reshape(m, -1))
        if not rows_a:  # nothing to limit: one always-true row keeps toppra's shapes valid
            rows_a, rows_b, rows_c = [np.zeros(m)], [np.zeros(m)], [-np.ones(m)]
        A, B, C = (np.column_stack(r) for r in (rows_a, rows_b, rows_c))  # (m, rows): 1-d columns and 2-d blocks
        n_rows = A.shape[1]
        return canlinear_colloc_to_interpolate(A, B, C, np.eye(n_rows), np.zeros(n_rows), None, None, gridpoints,
                                               identical=True)
