"""Compiled (numba) kernels of exo_opt.rnea: the recursive Newton–Euler pass over blocks of samples.

Imported only when numba is installed; exo_opt.rnea falls back to its numpy kernel otherwise.
Conventions (node frames, parameter layout) are those of exo_opt.rnea. Samples are processed in
blocks of BLOCK with the sample index innermost, so the compiler vectorises across samples; the
node recursion runs once per block.
"""

from __future__ import annotations

import numpy as np
from numba import njit

REVOLUTE = 0
BLOCK = 512  # samples per block (measured: 64..512 all beat one sample at a time; 512 was best)
_jit = njit(cache=True, fastmath=True)


@_jit
def _load(q, v, a, vi, start, nb, qq, qd, qa, cs, sn):
    """Joint coordinates of samples start..start+nb, node-major, with their cosines and sines."""
    for i in range(vi.shape[0]):
        col = vi[i]
        for k in range(nb):
            x = q[start + k, col]
            qq[i, k] = x
            cs[i, k] = np.cos(x)
            sn[i, k] = np.sin(x)
            qd[i, k] = v[start + k, col]
            qa[i, k] = a[start + k, col]


@njit(cache=True, fastmath=True, inline="always")
def _to_f_prime(e, r0, r1, r2, w0, w1, w2, u0, u1, u2):
    """A parent motion vector [w; u] in F' coordinates at its origin: E w, E (u + w x r)."""
    t0, t1, t2 = u0 + w1 * r2 - w2 * r1, u1 + w2 * r0 - w0 * r2, u2 + w0 * r1 - w1 * r0
    return (e[0, 0] * w0 + e[0, 1] * w1 + e[0, 2] * w2, e[1, 0] * w0 + e[1, 1] * w1 + e[1, 2] * w2,
            e[2, 0] * w0 + e[2, 1] * w1 + e[2, 2] * w2, e[0, 0] * t0 + e[0, 1] * t1 + e[0, 2] * t2,
            e[1, 0] * t0 + e[1, 1] * t1 + e[1, 2] * t2, e[2, 0] * t0 + e[2, 1] * t1 + e[2, 2] * t2)


@_jit
def _forward(kind, parent, E, r, gravity, nb, qq, qd, qa, cs, sn, vel, acc):
    """vel[i] = [w; u] and spatial acceleration acc[i] = [dw; du] (6, block) of every node."""
    for i in range(kind.shape[0]):
        p = parent[i]
        e = E[i]
        r0, r1, r2 = r[i, 0], r[i, 1], r[i, 2]
        revolute = kind[i] == REVOLUTE
        for k in range(nb):
            if p < 0:  # the world: at rest, accelerating upwards at -g
                wp0 = wp1 = wp2 = up0 = up1 = up2 = ap0 = ap1 = ap2 = 0.0
                bp0, bp1, bp2 = -gravity[0], -gravity[1], -gravity[2]
            else:
                wp0, wp1, wp2 = vel[p, 0, k], vel[p, 1, k], vel[p, 2, k]
                up0, up1, up2 = vel[p, 3, k], vel[p, 4, k], vel[p, 5, k]
                ap0, ap1, ap2 = acc[p, 0, k], acc[p, 1, k], acc[p, 2, k]
                bp0, bp1, bp2 = acc[p, 3, k], acc[p, 4, k], acc[p, 5, k]
            w0, w1, w2, u0, u1, u2 = _to_f_prime(e, r0, r1, r2, wp0, wp1, wp2, up0, up1, up2)
            a0, a1, a2, b0, b1, b2 = _to_f_prime(e, r0, r1, r2, ap0, ap1, ap2, bp0, bp1, bp2)
            dq, ddq = qd[i, k], qa[i, k]
            if revolute:  # Rz(q)^T, then + S qd, + S qdd + v x S qd
                c, s = cs[i, k], sn[i, k]
                w0, w1 = c * w0 + s * w1, c * w1 - s * w0
                u0, u1 = c * u0 + s * u1, c * u1 - s * u0
                a0, a1 = c * a0 + s * a1, c * a1 - s * a0
                b0, b1 = c * b0 + s * b1, c * b1 - s * b0
                w2 += dq
                a0 += w1 * dq
                a1 -= w0 * dq
                a2 += ddq
                b0 += u1 * dq
                b1 -= u0 * dq
            else:  # translation q e_z: u + w x (q e_z), then + S qd, + S qdd + v x S qd
                x = qq[i, k]
                u0 += w1 * x
                u1 -= w0 * x
                b0 += a1 * x
                b1 -= a0 * x
                u2 += dq
                b0 += w1 * dq
                b1 -= w0 * dq
                b2 += ddq
            vel[i, 0, k], vel[i, 1, k], vel[i, 2, k] = w0, w1, w2
            vel[i, 3, k], vel[i, 4, k], vel[i, 5, k] = u0, u1, u2
            acc[i, 0, k], acc[i, 1, k], acc[i, 2, k] = a0, a1, a2
            acc[i, 3, k], acc[i, 4, k], acc[i, 5, k] = b0, b1, b2


@_jit
def _body_force(m, h, I, vel, acc, nb, out):
    """out (6, block) = I a + v x* I v: spatial force [moment; force] of one node about its origin."""
    h0, h1, h2 = h[0], h[1], h[2]
    i00, i01, i02, i11, i12, i22 = I[0, 0], I[0, 1], I[0, 2], I[1, 1], I[1, 2], I[2, 2]
    for k in range(nb):
        w0, w1, w2, u0, u1, u2 = vel[0, k], vel[1, k], vel[2, k], vel[3, k], vel[4, k], vel[5, k]
        a0, a1, a2, b0, b1, b2 = acc[0, k], acc[1, k], acc[2, k], acc[3, k], acc[4, k], acc[5, k]
        # momentum: angular n = I w + h x u, linear f = m u + w x h
        n0 = i00 * w0 + i01 * w1 + i02 * w2 + h1 * u2 - h2 * u1
        n1 = i01 * w0 + i11 * w1 + i12 * w2 + h2 * u0 - h0 * u2
        n2 = i02 * w0 + i12 * w1 + i22 * w2 + h0 * u1 - h1 * u0
        f0 = m * u0 + w1 * h2 - w2 * h1
        f1 = m * u1 + w2 * h0 - w0 * h2
        f2 = m * u2 + w0 * h1 - w1 * h0
        # moment = I dw + h x du + w x n + u x f ; force = m du + dw x h + w x f
        out[0, k] = i00 * a0 + i01 * a1 + i02 * a2 + h1 * b2 - h2 * b1 + w1 * n2 - w2 * n1 + u1 * f2 - u2 * f1
        out[1, k] = i01 * a0 + i11 * a1 + i12 * a2 + h2 * b0 - h0 * b2 + w2 * n0 - w0 * n2 + u2 * f0 - u0 * f2
        out[2, k] = i02 * a0 + i12 * a1 + i22 * a2 + h0 * b1 - h1 * b0 + w0 * n1 - w1 * n0 + u0 * f1 - u1 * f0
        out[3, k] = m * b0 + a1 * h2 - a2 * h1 + w1 * f2 - w2 * f1
        out[4, k] = m * b1 + a2 * h0 - a0 * h2 + w2 * f0 - w0 * f2
        out[5, k] = m * b2 + a0 * h1 - a1 * h0 + w0 * f1 - w1 * f0


@_jit
def _transmit(e, r, revolute, qq, cs, sn, nb, f, out):
    """out (6, block) += the child's force f (6, block) as seen by the parent node (its frame, origin)."""
    r0, r1, r2 = r[0], r[1], r[2]
    for k in range(nb):
        if revolute:  # Rz(q) back to F'
            c, s = cs[k], sn[k]
            n0, n1 = c * f[0, k] - s * f[1, k], s * f[0, k] + c * f[1, k]
            g0, g1 = c * f[3, k] - s * f[4, k], s * f[3, k] + c * f[4, k]
        else:  # moment about the F' origin: n + (q e_z) x f
            x = qq[k]
            g0, g1 = f[3, k], f[4, k]
            n0, n1 = f[0, k] - x * g1, f[1, k] + x * g0
        n2, g2 = f[2, k], f[5, k]
        # E^T to parent coordinates, moment about the parent origin: + r x F
        F0 = e[0, 0] * g0 + e[1, 0] * g1 + e[2, 0] * g2
        F1 = e[0, 1] * g0 + e[1, 1] * g1 + e[2, 1] * g2
        F2 = e[0, 2] * g0 + e[1, 2] * g1 + e[2, 2] * g2
        out[0, k] += e[0, 0] * n0 + e[1, 0] * n1 + e[2, 0] * n2 + r1 * F2 - r2 * F1
        out[1, k] += e[0, 1] * n0 + e[1, 1] * n1 + e[2, 1] * n2 + r2 * F0 - r0 * F2
        out[2, k] += e[0, 2] * n0 + e[1, 2] * n1 + e[2, 2] * n2 + r0 * F1 - r1 * F0
        out[3, k] += F0
        out[4, k] += F1
        out[5, k] += F2


@_jit
def rnea(kind, parent, vi, E, r, mass, h, inertia, gravity, q, v, a, tau):
    """tau[k, vi] for every sample k (damping and reflected inertia are added by the caller)."""
    n, N, B = kind.shape[0], q.shape[0], BLOCK
    qq, qd, qa, cs, sn = np.empty((n, B)), np.empty((n, B)), np.empty((n, B)), np.empty((n, B)), np.empty((n, B))
    vel, acc, force = np.empty((n, 6, B)), np.empty((n, 6, B)), np.empty((n, 6, B))
    for start in range(0, N, B):
        nb = min(B, N - start)
        _load(q, v, a, vi, start, nb, qq, qd, qa, cs, sn)
        _forward(kind, parent, E, r, gravity, nb, qq, qd, qa, cs, sn, vel, acc)
        for i in range(n):
            _body_force(mass[i], h[i], inertia[i], vel[i], acc[i], nb, force[i])
        for i in range(n - 1, -1, -1):
            row = 2 if kind[i] == REVOLUTE else 5
            for k in range(nb):
                tau[start + k, vi[i]] = force[i, row, k]
            if parent[i] >= 0:
                _transmit(E[i], r[i], kind[i] == REVOLUTE, qq[i], cs[i], sn[i], nb, force[i], force[parent[i]])


@_jit
def rnea_sets(kind, parent, vi, E, r, group, mass, h, inertia, gravity, q, v, a, tau):
    """tau[s, k, vi] of parameter set s (mass[s], h[s], inertia[s]: the node parameters) on geometry
    group[s] (E[g], r[g]) at every sample k: `rnea` for many sets along one trajectory, the joint
    coordinates' sines and cosines loaded once per block, the kinematics once per geometry, the force
    recursion once per set (the same helpers, so the same numbers as `rnea` set by set). Sets sorted by
    group. Damping and reflected inertia are added by the caller; without them tau is linear in the set's
    parameters (exo_opt.sweeps.linear: per-kg and per-payload anchors)."""
    n, N, S = kind.shape[0], q.shape[0], group.shape[0]
    B = max(1, min(BLOCK, N))  # compact scratch for short trajectories (the same blocks: one of N samples when N <= BLOCK)
    qq, qd, qa, cs, sn = np.empty((n, B)), np.empty((n, B)), np.empty((n, B)), np.empty((n, B)), np.empty((n, B))
    vel, acc, force = np.empty((n, 6, B)), np.empty((n, 6, B)), np.empty((n, 6, B))
    for start in range(0, N, B):
        nb = min(B, N - start)
        _load(q, v, a, vi, start, nb, qq, qd, qa, cs, sn)
        s = 0
        while s < S:
            g = group[s]
            _forward(kind, parent, E[g], r[g], gravity, nb, qq, qd, qa, cs, sn, vel, acc)
            while s < S and group[s] == g:
                for i in range(n):
                    _body_force(mass[s, i], h[s, i], inertia[s, i], vel[i], acc[i], nb, force[i])
                for i in range(n - 1, -1, -1):
                    row = 2 if kind[i] == REVOLUTE else 5
                    for k in range(nb):
                        tau[s, start + k, vi[i]] = force[i, row, k]
                    if parent[i] >= 0:
                        _transmit(E[g, i], r[g, i], kind[i] == REVOLUTE, qq[i], cs[i], sn[i], nb, force[i],
                                  force[parent[i]])
                s += 1


@_jit
def anchor_torques(kind, parent, vi, E, r0, r1, scales, kinds, pmass, ph, pI, E_last, r_last, m_last, h_last, I_last,
                   gravity, q, v, a, tau):
    """rnea_sets on the sets of exo_opt.sweeps.linear's anchors, built here from its ParameterMap: set l K + k
    (l < L = len(scales), k < K = len(kinds)) is kind kinds[k] at s_L = scales[l] (offsets r0 + s_L r1, node
    parameters sum_j s_L^j p[kinds[k], j]) on the rotations E; the last set (tau[L K]) is the one given
    (E_last, r_last, m_last, h_last, I_last: Drake's parameters at the check point)."""
    n, L, K = kind.shape[0], scales.shape[0], kinds.shape[0]
    S = L * K + 1
    rot, off = np.empty((L + 1, n, 3, 3)), np.empty((L + 1, n, 3))
    group = np.empty(S, dtype=np.int64)
    mass, h, inertia = np.empty((S, n)), np.empty((S, n, 3)), np.empty((S, n, 3, 3))
    for l in range(L):
        x = scales[l]
        w1, w2 = x, x * x
        rot[l] = E
        for i in range(n):
            for c in range(3):
                off[l, i, c] = r0[i, c] + x * r1[i, c]
        for k in range(K):
            s, u = l * K + k, kinds[k]
            group[s] = l
            for i in range(n):
                mass[s, i] = pmass[u, 0, i] + w1 * pmass[u, 1, i] + w2 * pmass[u, 2, i]
                for c in range(3):
                    h[s, i, c] = ph[u, 0, i, c] + w1 * ph[u, 1, i, c] + w2 * ph[u, 2, i, c]
                    for d in range(3):
                        inertia[s, i, c, d] = pI[u, 0, i, c, d] + w1 * pI[u, 1, i, c, d] + w2 * pI[u, 2, i, c, d]
    rot[L], off[L], group[S - 1] = E_last, r_last, L
    mass[S - 1], h[S - 1], inertia[S - 1] = m_last, h_last, I_last
    rnea_sets(kind, parent, vi, rot, off, group, mass, h, inertia, gravity, q, v, a, tau)


@_jit
def regressor(kind, parent, vi, E, r, gravity, q, v, a, Y):
    """Y[k, vi[j], i, c] += torque at joint j per unit of node i's inertial parameter c at sample k.

    Parameters c: [m, h_x, h_y, h_z, I_xx, I_yy, I_zz, I_xy, I_xz, I_yz] (node frame, about its
    origin). Y must come zeroed: entries of joints that are not ancestors of a node stay 0.
    """
    n, N, B = kind.shape[0], q.shape[0], BLOCK
    qq, qd, qa, cs, sn = np.empty((n, B)), np.empty((n, B)), np.empty((n, B)), np.empty((n, B)), np.empty((n, B))
    vel, acc = np.empty((n, 6, B)), np.empty((n, 6, B))
    f, g = np.empty((6, B)), np.empty((6, B))
    hs, Is = np.zeros((10, 3)), np.zeros((10, 3, 3))
    ms = np.zeros(10)
    ms[0] = 1.0
    for c in range(3):
        hs[1 + c, c] = 1.0
        Is[4 + c, c, c] = 1.0
    Is[7, 0, 1] = Is[7, 1, 0] = 1.0
    Is[8, 0, 2] = Is[8, 2, 0] = 1.0
    Is[9, 1, 2] = Is[9, 2, 1] = 1.0
    for start in range(0, N, B):
        nb = min(B, N - start)
        _load(q, v, a, vi, start, nb, qq, qd, qa, cs, sn)
        _forward(kind, parent, E, r, gravity, nb, qq, qd, qa, cs, sn, vel, acc)
        for i in range(n):
            for c in range(10):
                _body_force(ms[c], hs[c], Is[c], vel[i], acc[i], nb, f)
                j = i
                while True:
                    row = 2 if kind[j] == REVOLUTE else 5
                    for k in range(nb):
                        Y[start + k, vi[j], i, c] = f[row, k]
                    if parent[j] < 0:
                        break
                    g[:, :nb] = 0.0
                    _transmit(E[j], r[j], kind[j] == REVOLUTE, qq[j], cs[j], sn[j], nb, f, g)
                    f[:, :nb] = g[:, :nb]
                    j = parent[j]


@_jit
def skyline(ys_sorted, zs_sorted, keep):
    """keep[i] = True where point i of a list sorted by x descending (then y, z descending) is dominated
    by no earlier point in (y, z): exo_opt.actuators.select._pareto's staircase sweep, step for step
    (the same points kept; tests/test_select.py compares both)."""
    n = ys_sorted.shape[0]
    ys, zs = np.empty(n), np.empty(n)
    L = 0
    for i in range(n):
        y, z = ys_sorted[i], zs_sorted[i]
        lo, hi = 0, L  # bisect_left(ys[:L], y)
        while lo < hi:
            mid = (lo + hi) // 2
            if ys[mid] < y:
                lo = mid + 1
            else:
                hi = mid
        k = lo
        if k < L and zs[k] >= z:
            keep[i] = False
            continue
        keep[i] = True
        j = k
        while j > 0 and zs[j - 1] <= z:
            j -= 1
        if k > j:  # del ys[j:k], zs[j:k]
            for m in range(k, L):
                ys[m - (k - j)] = ys[m]
                zs[m - (k - j)] = zs[m]
            L -= k - j
        if j < L and ys[j] == y:
            zs[j] = max(zs[j], z)
        else:  # insert at j
            for m in range(L, j, -1):
                ys[m] = ys[m - 1]
                zs[m] = zs[m - 1]
            ys[j] = y
            zs[j] = z
            L += 1


@njit(cache=True)  # no fastmath: zfl._cross's IEEE products and differences, bit for bit (no fused multiply-add)
def point_jacobians(pos, origin, rotation, revolute, moved, vi, J):
    """The translational Jacobian columns (exo_opt.springs.zfl.ChainKinematics.points) of points pos (N, P, 3):
    for each node k and point p it moves (moved[k, p]), column vi[k] of J (N, P, 3, nv, zeros) is z x (pos - o)
    (revolute) or z (prismatic), z the node's axis rotation[k, s, :, 2] and o its origin origin[k, s]."""
    N, P = pos.shape[0], pos.shape[1]
    for k in range(revolute.shape[0]):
        col = vi[k]
        for p in range(P):
            if not moved[k, p]:
                continue
            for s in range(N):
                z0, z1, z2 = rotation[k, s, 0, 2], rotation[k, s, 1, 2], rotation[k, s, 2, 2]
                if revolute[k]:
                    w0 = pos[s, p, 0] - origin[k, s, 0]
                    w1 = pos[s, p, 1] - origin[k, s, 1]
                    w2 = pos[s, p, 2] - origin[k, s, 2]
                    J[s, p, 0, col] = z1 * w2 - z2 * w1
                    J[s, p, 1, col] = z2 * w0 - z0 * w2
                    J[s, p, 2, col] = z0 * w1 - z1 * w0
                else:
                    J[s, p, 0, col] = z0
                    J[s, p, 1, col] = z1
                    J[s, p, 2, col] = z2


@njit(cache=True)  # no fastmath: numpy's `tau += m * u` term by term, two IEEE roundings each (no fused multiply-add)
def joint_torques(base, units, masses, j, out):
    """out (N,) = base[:, j] + masses[k]·units[k, :, j] added in k order, a mass equal to 0 skipped: column j of
    exo_opt.actuators.torque_basis.TorqueBasis.torques, as sizing._joint_requirement sums it."""
    N = base.shape[0]
    for s in range(N):
        out[s] = base[s, j]
    for k in range(masses.shape[0]):
        m = masses[k]
        if m != 0.0:
            for s in range(N):
                out[s] = out[s] + m * units[k, s, j]


@njit(cache=True)  # comparisons only
def next_block(peak, cont, speed, cspeed, mass, p_min, c_min, s_min, cs_min, start, size, out):
    """exo_opt.actuators.sizing.select_for's lightest-first search, one block: from position `start` of the
    drives sorted by mass, the positions i with peak[i] >= p_min, cont[i] >= c_min, speed[i] >= s_min and
    cspeed[i] >= cs_min, into out, until `size` are found and the mass changes (a level is never split).
    Returns (how many, where the next block starts: len(mass) when the drives are all seen)."""
    n = 0
    i = start
    N = mass.shape[0]
    while i < N:
        if peak[i] >= p_min and cont[i] >= c_min and speed[i] >= s_min and cspeed[i] >= cs_min:
            if n >= size and mass[i] != mass[out[n - 1]]:
                return n, i
            out[n] = i
            n += 1
        i += 1
    return n, N


@njit(cache=True)  # no fastmath: the same IEEE products and comparisons as the Python loop, bit for bit
def envelope_hull(c, m, keep):
    """exo_opt.actuators.select._envelope's convex-hull-trick pass over lines (c[k] + m[k]·a), sorted by slope:
    keep[k] True for the lines of the upper envelope (a line is dropped when its neighbours meet above it),
    returns how many. The same test, on the same numbers, as the Python loop (tests/test_select.py)."""
    n = c.shape[0]
    stack = np.empty(n, dtype=np.int64)
    top = 0
    for k in range(n):
        ci, mi = c[k], m[k]
        while top >= 2:
            a, b = stack[top - 2], stack[top - 1]
            if (c[a] - ci) * (m[b] - m[a]) <= (c[a] - c[b]) * (mi - m[a]):
                top -= 1
            else:
                break
        stack[top] = k
        top += 1
    for k in range(n):
        keep[k] = False
    for j in range(top):
        keep[stack[j]] = True
    return top


@njit(cache=True)  # no fastmath: numpy's elementwise IEEE operations, bit for bit
def requirement_excess(lo, hi, a, r_lo, r_hi, sq):
    """exo_opt.actuators.sizing._MassBound._bounds's elementwise part, per sample i: the interval
    [lo + min(r_lo a, r_hi a), hi + max(r_lo a, r_hi a)] of the torque, d = its distance from zero
    (lo if lo > 0, -hi if hi < 0, else 0); sq[i] = d², returns max d (NaN if any d is NaN, as np.max).
    The same operations as the numpy expressions there (tests/test_sizing.py compares the bits)."""
    peak = -np.inf
    nan = False
    for i in range(lo.shape[0]):
        x, y = r_lo * a[i], r_hi * a[i]
        mn = x if (x <= y or x != x) else y  # np.minimum / np.maximum: NaN propagates
        mx = x if (x >= y or x != x) else y
        low, high = lo[i] + mn, hi[i] + mx
        d = low if low > 0 else (-high if high < 0 else 0.0)
        if d != d:
            nan = True
        elif d > peak:
            peak = d
        sq[i] = d * d
    return np.nan if nan else peak


@njit(cache=True)  # no fastmath: the same IEEE operations, in the same order, as numpy's (bit for bit)
def series_summary(tau, v, t, peak_tau, rms_tau, peak_power):
    """Per joint: max |tau|, the trapezoidal RMS of tau over t, max |tau v| (exo_opt.dynamics.TorqueSeries's
    peak_abs_tau, rms_tau, peak_abs_power: numpy reduces axis 0 of these C-ordered arrays row by row,
    as here; tests/test_batched.py checks the bits)."""
    N, n = tau.shape
    for j in range(n):
        peak_tau[j] = 0.0
        peak_power[j] = 0.0
        rms_tau[j] = 0.0
    for k in range(N):
        for j in range(n):
            x = abs(tau[k, j])  # finite (validated trajectories): max from 0 equals numpy's max
            if x > peak_tau[j]:
                peak_tau[j] = x
            p = abs(tau[k, j] * v[k, j])
            if p > peak_power[j]:
                peak_power[j] = p
    for k in range(N - 1):
        d = t[k + 1] - t[k]
        for j in range(n):
            a, b = tau[k + 1, j], tau[k, j]
            rms_tau[j] += d * (a * a + b * b) / 2.0
    span = t[N - 1] - t[0]
    for j in range(n):
        rms_tau[j] = np.sqrt(rms_tau[j] / span)


@njit(cache=True)  # no fastmath: the IEEE operations of exo_opt.motion.timing's numpy evaluation, in its order
def ruckig_states(cum, table, t, q, v, a):
    """ruckig's rest-to-rest profiles (exo_opt.motion.timing._ruckig_path) at times t (m,): q, v, a (m, n).

    cum (n, P): every joint's phase start times (sorted); table (5, n, P): phase start time, p, v, a and jerk
    per phase. The phase of joint j at t is the last that starts at or before t (numpy's
    searchsorted(cum[j], t, "right") - 1, at least 0), integrated as ruckig's Trajectory.at_time does."""
    m, n, P = t.shape[0], cum.shape[0], cum.shape[1]
    for i in range(m):
        ti = t[i]
        for j in range(n):
            c = 0
            while c < P and cum[j, c] <= ti:
                c += 1
            k = c - 1 if c > 0 else 0
            dt = ti - table[0, j, k]
            vv, aa, jj = table[2, j, k], table[3, j, k], table[4, j, k]
            q[i, j] = table[1, j, k] + dt * (vv + dt * (aa / 2 + dt * jj / 6))
            v[i, j] = vv + dt * (aa + dt * jj / 2)
            a[i, j] = aa + dt * jj


@njit(cache=True)
def _verdict(m, lo, hi):
    """-1: the margin m fails beyond doubt (m < lo), 1: it passes beyond doubt (m >= hi), 0: too close to tell
    (NaN counts as 1, as select.evaluate's nan_to_num(nan=1.0))."""
    if m != m:
        return 1
    if m < lo:
        return -1
    if m >= hi:
        return 1
    return 0


@njit(cache=True, error_model="numpy", inline="always")
def _drive_verdict(i, peak, cont, speed, cspeed, a, u, v, cpt, i0, res, rth, tmax, env_c, env_m, moments,
                   peak_speed, rms_speed, tau, qdd, spd, ambient, alpha, head0, lo_m, hi_m):
    """first_feasible's verdict on drive i: -1 fails a check beyond doubt, 1 passes every one, 0 too close."""
    inf = np.inf
    ai = a[i]
    pk = -inf  # max_t |τ_t + a q̈_t|: the upper envelope's value, the largest of its lines at a
    for k in range(env_c.shape[0]):
        x = env_c[k] + env_m[k] * ai
        if x > pk:
            pk = x
    worst = -inf
    for k in range(moments.shape[0]):
        x = moments[k, 0] + ai * (2.0 * moments[k, 1] + ai * moments[k, 2])
        if x > worst:
            worst = x
    rms = np.sqrt(max(worst, 0.0))
    verdict = 1
    for m in (1.0 - pk / peak[i], 1.0 - rms / cont[i], 1.0 - peak_speed / speed[i], 1.0 - rms_speed / cspeed[i]):
        verdict = min(verdict, _verdict(m, lo_m, hi_m))
    if verdict >= 0:  # thermal (select._thermal, drive.thermal_current)
        c = cpt[i]
        rr = res[i] * rth[i]
        if rr > 0:
            head = max(tmax[i] - ambient, 0.0)
            i_max = np.sqrt(head / ((head0 + alpha * head) * rr))
        else:
            i_max = inf
        limit = max(i_max - i0[i], 0.0) / c if c > 0 else inf
        verdict = min(verdict, _verdict(1.0 - rms / limit, lo_m, hi_m))
    if verdict >= 0:  # speed–torque line: its free bounds, else the maximum over every sample
        lower = max(v[i] * pk, u[i] * peak_speed)
        upper = u[i] * peak_speed + v[i] * pk
        if 1.0 - upper < hi_m:
            if 1.0 - lower < lo_m:
                verdict = -1
            else:
                use = 0.0
                for k in range(tau.shape[0]):
                    x = u[i] * spd[k] + v[i] * abs(tau[k] + ai * qdd[k])
                    if x > use:
                        use = x
                verdict = min(verdict, _verdict(1.0 - use, lo_m, hi_m))
    return verdict


@njit(cache=True, error_model="numpy")  # IEEE division (x/0 = ±inf, 0/0 = NaN, as numpy's); margins judged with a slack
def first_feasible(peak, cont, speed, cspeed, mass, a, u, v, cpt, i0, res, rth, tmax,
                   env_c, env_m, moments, peak_speed, rms_speed, tau, qdd, spd,
                   p_min, c_min, s_min, cs_min, ambient, alpha, t_ref, tol, slack, keep):
    """exo_opt.actuators.sizing.select_for's lightest-first search without its per-block numpy evaluation: over
    drives sorted by mass (the _SortedView arrays), the position range [lo, hi) of the lightest mass level that
    holds a drive passing every check of select.evaluate beyond doubt (peak, RMS, speed, continuous speed,
    thermal, speed–torque line; each margin >= -tol + slack), when every lighter drive that meets the necessary
    conditions (p_min, c_min, s_min, cs_min: next_block's) fails some check beyond doubt (margin < -tol - slack).
    keep[j] (j in [lo, hi)): drive j meets the necessary conditions and fails no check beyond doubt.
    Returns (1, lo, hi), or (0, i, i) at the first drive too close to call (the caller then evaluates in numpy),
    or (0, N, N) when no drive passes. The margins are the module docstring's of select.py, computed here once
    per drive in plain float64; numpy's vectorised forms differ from them by a few ulps, far inside `slack`."""
    N = mass.shape[0]
    lo_m, hi_m = -tol - slack, -tol + slack
    head0 = 1.0 + alpha * (ambient - t_ref)
    for i in range(N):
        if not (peak[i] >= p_min and cont[i] >= c_min and speed[i] >= s_min and cspeed[i] >= cs_min):
            continue
        verdict = _drive_verdict(i, peak, cont, speed, cspeed, a, u, v, cpt, i0, res, rth, tmax, env_c, env_m,
                                 moments, peak_speed, rms_speed, tau, qdd, spd, ambient, alpha, head0, lo_m, hi_m)
        if verdict < 0:
            continue
        if verdict == 0 or not mass[i] < np.inf:
            return 0, i, i
        lo = i
        while lo > 0 and mass[lo - 1] == mass[i]:
            lo -= 1
        hi = i + 1
        while hi < N and mass[hi] == mass[i]:
            hi += 1
        for j in range(lo, hi):
            keep[j] = j == i or (j > i and peak[j] >= p_min and cont[j] >= c_min and speed[j] >= s_min
                                 and cspeed[j] >= cs_min and _drive_verdict(
                j, peak, cont, speed, cspeed, a, u, v, cpt, i0, res, rth, tmax, env_c, env_m, moments, peak_speed,
                rms_speed, tau, qdd, spd, ambient, alpha, head0, lo_m, hi_m) >= 0)
        return 1, lo, hi
    return 0, N, N


@njit(cache=True)  # no fastmath: plain IEEE products and sums in a fixed order (the same bits for any batch)
def weighted_rows(c, A, out):
    """out[p] = c[p, 0] A[0] + c[p, 1] A[1] + ... (left to right): a point's torques (exo_opt.sweeps.linear's
    anchors weighted by its coefficients), row by row, so a point's numbers do not depend on the others."""
    P, K, M = c.shape[0], c.shape[1], A.shape[1]
    for p in range(P):
        for m in range(M):
            out[p, m] = c[p, 0] * A[0, m]
        for k in range(1, K):
            w = c[p, k]
            for m in range(M):
                out[p, m] += w * A[k, m]


@njit(cache=True)  # no fastmath: weighted_rows' and series_summary's operations, bit for bit
def weighted_summaries(c, A, v, t, out):
    """out[p] = series_summary (peak |tau|, RMS tau, peak |tau v| per joint) of the torques weighted_rows
    gives point p (tau (N, nv) = row p reshaped): the summaries of many points without a TorqueSeries each.
    The points are the innermost loop (vectorised across points); each point's operations are weighted_rows'
    then series_summary's, in their order, so its numbers are the same whatever the other points."""
    P, K, N, n = c.shape[0], c.shape[1], v.shape[0], v.shape[1]
    cT = np.ascontiguousarray(c.T)
    peak, power, rms = np.zeros((n, P)), np.zeros((n, P)), np.zeros((n, P))
    buf = np.empty((2, n, P))
    for k in range(N):
        cur, prev = buf[k % 2], buf[(k + 1) % 2]
        for j in range(n):
            m = k * n + j
            x = cur[j]
            a0 = A[0, m]
            for p in range(P):
                x[p] = cT[0, p] * a0
            for q in range(1, K):
                aq = A[q, m]
                for p in range(P):
                    x[p] += cT[q, p] * aq
            vk = v[k, j]
            pk, pw = peak[j], power[j]
            for p in range(P):
                y = abs(x[p])
                pk[p] = y if y > pk[p] else pk[p]
                z = abs(x[p] * vk)
                pw[p] = z if z > pw[p] else pw[p]
        if k > 0:
            d = t[k] - t[k - 1]
            for j in range(n):
                x, b, r = cur[j], prev[j], rms[j]
                for p in range(P):
                    r[p] += d * (x[p] * x[p] + b[p] * b[p]) / 2.0
    span = t[N - 1] - t[0]
    for p in range(P):
        for j in range(n):
            out[p, 0, j] = peak[j, p]
            out[p, 1, j] = np.sqrt(rms[j, p] / span)
            out[p, 2, j] = power[j, p]


@njit(cache=True)  # no fastmath: plain IEEE operations (exo_opt.sweeps.linear's numpy form differs by round-off only)
def subject_parameters(node, kind, scaled, M6, X_CB, R_CM, m0, m1, Ra, X_PF, f0, f1, X_CP, parent, mass, h, I, E,
                       offset):
    """exo_opt.sweeps.linear.parameter_map's arithmetic (see there) on what it read from the Context: per body b
    (its node, kind, whether set_subject scales it) the spatial inertia M6[b] (Drake's 6x6, about and in the body
    frame), its pose X_CB[b] (3x4) in the node's child body; per node i its joint frame M in the child body
    (R_CM, translation m0 + s_L m1), the parent-side frame F in its body (X_PF rotation, f0 + s_L f1), that body
    in the parent node's child body (or the world) X_CP. Out: mass (3, 3, n), h (3, 3, n, 3), I (3, 3, n, 3, 3)
    by kind and power of s_L in node frames; E (n, 3, 3); offset (2, n, 3)."""
    n = Ra.shape[0]
    mass[:] = 0.0
    h[:] = 0.0
    I[:] = 0.0
    hM = np.zeros((3, 2, n, 3))  # joint-frame (M) coordinates, then rotated to the node frame
    IM = np.zeros((3, 3, n, 3, 3))
    c = np.empty(3)
    Ic = np.empty((3, 3))
    R = np.empty((3, 3))
    d0 = np.empty(3)
    d1 = np.empty(3)
    IcM = np.empty((3, 3))
    for b in range(node.shape[0]):
        i, k = node[b], kind[b]
        m = M6[b, 3, 3]
        if m > 0.0:
            c[0], c[1], c[2] = M6[b, 2, 4] / m, M6[b, 0, 5] / m, M6[b, 1, 3] / m
        else:
            c[:] = 0.0
        cc = c[0] * c[0] + c[1] * c[1] + c[2] * c[2]
        for x in range(3):
            for y in range(3):
                Ic[x, y] = M6[b, x, y] - m * ((cc if x == y else 0.0) - c[x] * c[y])
        for x in range(3):  # R_MB = R_CM^T R_CB
            for y in range(3):
                R[x, y] = R_CM[i, 0, x] * X_CB[b, 0, y] + R_CM[i, 1, x] * X_CB[b, 1, y] + R_CM[i, 2, x] * X_CB[b, 2, y]
        for x in range(3):
            q0 = (R_CM[i, 0, x] * (X_CB[b, 0, 3] - m0[i, 0]) + R_CM[i, 1, x] * (X_CB[b, 1, 3] - m0[i, 1])
                  + R_CM[i, 2, x] * (X_CB[b, 2, 3] - m0[i, 2]))
            q1 = -(R_CM[i, 0, x] * m1[i, 0] + R_CM[i, 1, x] * m1[i, 1] + R_CM[i, 2, x] * m1[i, 2])
            rc = R[x, 0] * c[0] + R[x, 1] * c[1] + R[x, 2] * c[2]
            d0[x] = q0 if scaled[b] else q0 + rc
            d1[x] = q1 + rc if scaled[b] else q1
        for x in range(3):  # R Ic R^T
            for y in range(3):
                s = 0.0
                for u in range(3):
                    s += R[x, u] * (Ic[u, 0] * R[y, 0] + Ic[u, 1] * R[y, 1] + Ic[u, 2] * R[y, 2])
                IcM[x, y] = s
        mass[k, 0, i] += m
        a00 = d0[0] * d0[0] + d0[1] * d0[1] + d0[2] * d0[2]
        a01 = d0[0] * d1[0] + d0[1] * d1[1] + d0[2] * d1[2]
        a11 = d1[0] * d1[0] + d1[1] * d1[1] + d1[2] * d1[2]
        for x in range(3):
            hM[k, 0, i, x] += m * d0[x]
            hM[k, 1, i, x] += m * d1[x]
            for y in range(3):
                e = 1.0 if x == y else 0.0
                IM[k, 0, i, x, y] += m * (a00 * e - d0[x] * d0[y]) + (0.0 if scaled[b] else IcM[x, y])
                IM[k, 1, i, x, y] += m * ((a01 * e - d0[x] * d1[y]) + (a01 * e - d1[x] * d0[y]))
                IM[k, 2, i, x, y] += m * (a11 * e - d1[x] * d1[y]) + (IcM[x, y] if scaled[b] else 0.0)
    for k in range(3):  # node coordinates: Ra^T h, Ra^T I Ra
        for i in range(n):
            for j in range(3):
                for x in range(3):
                    s = 0.0
                    if j < 2:
                        for u in range(3):
                            s += Ra[i, u, x] * hM[k, j, i, u]
                        h[k, j, i, x] = s
                    for y in range(3):
                        s = 0.0
                        for u in range(3):
                            for w in range(3):
                                s += Ra[i, u, x] * IM[k, j, i, u, w] * Ra[i, w, y]
                        I[k, j, i, x, y] = s
    for i in range(n):  # the parent frame F of joint i in the parent node's joint frame (or the world's)
        p = parent[i]
        for x in range(3):
            for y in range(3):  # rot = R_Cm^T R_CP R_PF; E = Ra^T rot^T Ra_parent
                s = 0.0
                for u in range(3):
                    rcp = X_CP[i, u, 0] * X_PF[i, 0, y] + X_CP[i, u, 1] * X_PF[i, 1, y] + X_CP[i, u, 2] * X_PF[i, 2, y]
                    s += (R_CM[p, u, x] if p >= 0 else (1.0 if u == x else 0.0)) * rcp
                R[x, y] = s
        for x in range(3):
            t0 = 0.0
            t1 = 0.0
            for u in range(3):
                a = X_CP[i, u, 3] + X_CP[i, u, 0] * f0[i, 0] + X_CP[i, u, 1] * f0[i, 1] + X_CP[i, u, 2] * f0[i, 2]
                b1 = X_CP[i, u, 0] * f1[i, 0] + X_CP[i, u, 1] * f1[i, 1] + X_CP[i, u, 2] * f1[i, 2]
                if p >= 0:
                    a -= m0[p, u]
                    b1 -= m1[p, u]
                    t0 += R_CM[p, u, x] * a
                    t1 += R_CM[p, u, x] * b1
                elif u == x:
                    t0 += a
                    t1 += b1
            d0[x] = t0
            d1[x] = t1
        for x in range(3):  # offset: Ra_parent^T t
            s0 = 0.0
            s1 = 0.0
            for u in range(3):
                rp = Ra[p, u, x] if p >= 0 else (1.0 if u == x else 0.0)
                s0 += rp * d0[u]
                s1 += rp * d1[u]
            offset[0, i, x] = s0
            offset[1, i, x] = s1
            for y in range(3):
                s = 0.0
                for u in range(3):
                    for w in range(3):
                        s += Ra[i, u, x] * R[w, u] * (Ra[p, w, y] if p >= 0 else (1.0 if w == y else 0.0))
                E[i, x, y] = s
