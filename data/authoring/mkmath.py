"""Small vector, quaternion, Euler and spline helpers for the sample authoring scripts.

Conventions are motionkb's (docs/json-clip.md, motion/euler.h): right-handed, Y up, metres,
radians inside. Quaternions are tuples (w, x, y, z). An Euler order "ZXY" means
R = Rz(a0) * Rx(a1) * Ry(a2). Standard library only.
"""

import math

AXES = {"X": (1.0, 0.0, 0.0), "Y": (0.0, 1.0, 0.0), "Z": (0.0, 0.0, 1.0)}


# ---------------------------------------------------------------- vectors


def add(a, b):
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


def sub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def scale(a, s):
    return (a[0] * s, a[1] * s, a[2] * s)


def lerp(a, b, s):
    return add(a, scale(sub(b, a), s))


def dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def length(a):
    return math.sqrt(dot(a, a))


def normalize(a):
    n = length(a)
    return scale(a, 1.0 / n)


def horizontal(a):
    return math.hypot(a[0], a[2])


# ---------------------------------------------------------------- quaternions

IDENTITY = (1.0, 0.0, 0.0, 0.0)


def qmul(a, b):
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return (
        aw * bw - ax * bx - ay * by - az * bz,
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
    )


def qconj(q):
    return (q[0], -q[1], -q[2], -q[3])


def qnormalize(q):
    n = math.sqrt(sum(c * c for c in q))
    return tuple(c / n for c in q)


def qrot(q, v):
    p = qmul(qmul(q, (0.0, v[0], v[1], v[2])), qconj(q))
    return (p[1], p[2], p[3])


def qaxis(axis, angle):
    s = math.sin(angle * 0.5)
    a = AXES[axis] if isinstance(axis, str) else normalize(axis)
    return (math.cos(angle * 0.5), a[0] * s, a[1] * s, a[2] * s)


def qchain(*qs):
    out = IDENTITY
    for q in qs:
        out = qmul(out, q)
    return out


def qpow(q, s):
    """q^s: the same axis, s times the angle (shorter arc)."""
    if q[0] < 0.0:
        q = tuple(-c for c in q)
    vn = math.sqrt(q[1] * q[1] + q[2] * q[2] + q[3] * q[3])
    if vn < 1e-12:
        return IDENTITY
    half = math.atan2(vn, q[0])
    axis = (q[1] / vn, q[2] / vn, q[3] / vn)
    return qaxis(axis, 2.0 * half * s)


def qangle(a, b):
    """Angle of the rotation between a and b, radians."""
    d = abs(sum(x * y for x, y in zip(a, b)))
    return 2.0 * math.acos(min(1.0, d))


def qfrom_basis(x, y, z):
    """The rotation whose matrix columns are the orthonormal vectors x, y, z."""
    m = ((x[0], y[0], z[0]), (x[1], y[1], z[1]), (x[2], y[2], z[2]))
    return qfrom_matrix(m)


def qfrom_matrix(m):
    tr = m[0][0] + m[1][1] + m[2][2]
    if tr > 0.0:
        s = math.sqrt(tr + 1.0) * 2.0
        q = (0.25 * s, (m[2][1] - m[1][2]) / s, (m[0][2] - m[2][0]) / s, (m[1][0] - m[0][1]) / s)
    elif m[0][0] > m[1][1] and m[0][0] > m[2][2]:
        s = math.sqrt(1.0 + m[0][0] - m[1][1] - m[2][2]) * 2.0
        q = ((m[2][1] - m[1][2]) / s, 0.25 * s, (m[0][1] + m[1][0]) / s, (m[0][2] + m[2][0]) / s)
    elif m[1][1] > m[2][2]:
        s = math.sqrt(1.0 + m[1][1] - m[0][0] - m[2][2]) * 2.0
        q = ((m[0][2] - m[2][0]) / s, (m[0][1] + m[1][0]) / s, 0.25 * s, (m[1][2] + m[2][1]) / s)
    else:
        s = math.sqrt(1.0 + m[2][2] - m[0][0] - m[1][1]) * 2.0
        q = ((m[1][0] - m[0][1]) / s, (m[0][2] + m[2][0]) / s, (m[1][2] + m[2][1]) / s, 0.25 * s)
    return qnormalize(q)


def qto_matrix(q):
    w, x, y, z = q
    return (
        (1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)),
        (2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)),
        (2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)),
    )


def qrotation_between(a, b):
    """The shortest rotation taking direction a to direction b."""
    a, b = normalize(a), normalize(b)
    c = cross(a, b)
    d = dot(a, b)
    if d < -0.999999:
        perp = cross(a, (1.0, 0.0, 0.0))
        if length(perp) < 1e-6:
            perp = cross(a, (0.0, 1.0, 0.0))
        return qaxis(perp, math.pi)
    return qnormalize((1.0 + d, c[0], c[1], c[2]))


# ---------------------------------------------------------------- Euler angles

_INDEX = {"X": 0, "Y": 1, "Z": 2}


def euler_to_q(order, angles):
    return qchain(*(qaxis(order[i], angles[i]) for i in range(3)))


def q_to_euler(order, q):
    """Angles in listed order, the middle one in [-pi/2, pi/2] (motion/euler.h's EulerFromQuat)."""
    m = qto_matrix(q)
    i, j, k = (_INDEX[c] for c in order)
    cyclic = (j - i) % 3 == 1
    if cyclic:
        b = math.asin(max(-1.0, min(1.0, m[i][k])))
        a = math.atan2(-m[j][k], m[k][k])
        c = math.atan2(-m[i][j], m[i][i])
    else:
        b = math.asin(max(-1.0, min(1.0, -m[i][k])))
        a = math.atan2(m[j][k], m[k][k])
        c = math.atan2(m[i][j], m[i][i])
    return (a, b, c)


def _self_test():
    import random

    rng = random.Random(7)
    for order in ("XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX"):
        for _ in range(50):
            ang = (rng.uniform(-3, 3), rng.uniform(-1.5, 1.5), rng.uniform(-3, 3))
            back = q_to_euler(order, euler_to_q(order, ang))
            err = qangle(euler_to_q(order, ang), euler_to_q(order, back))
            assert err < 1e-6, (order, ang, back)
            assert max(abs(x - y) for x, y in zip(ang, back)) < 1e-9, (order, ang, back)


_self_test()


# ---------------------------------------------------------------- easing


def clamp01(u):
    return 0.0 if u < 0.0 else 1.0 if u > 1.0 else u


def smoothstep(u):
    u = clamp01(u)
    return u * u * (3.0 - 2.0 * u)


def minjerk(u):
    u = clamp01(u)
    return u * u * u * (10.0 - 15.0 * u + 6.0 * u * u)


def hermite(p0, p1, m0, m1, u):
    """Cubic Hermite on [0, 1]; m0 and m1 are derivatives with respect to u."""
    u2, u3 = u * u, u * u * u
    return ((2 * u3 - 3 * u2 + 1) * p0 + (u3 - 2 * u2 + u) * m0 + (-2 * u3 + 3 * u2) * p1 +
            (u3 - u2) * m1)


# ---------------------------------------------------------------- splines
# An interpolating C2 cubic spline through (t_i, y_i): the same curve as an interpolating cubic
# B-spline with knots at the keys (natural ends, or periodic). Used only to preview what the
# C++ bake (motion/bspline.h) will make of the keys.


def _solve_tridiagonal(a, b, c, d):
    n = len(d)
    cp, dp = [0.0] * n, [0.0] * n
    cp[0] = c[0] / b[0]
    dp[0] = d[0] / b[0]
    for i in range(1, n):
        m = b[i] - a[i] * cp[i - 1]
        cp[i] = c[i] / m if i < n - 1 else 0.0
        dp[i] = (d[i] - a[i] * dp[i - 1]) / m
    x = [0.0] * n
    x[-1] = dp[-1]
    for i in range(n - 2, -1, -1):
        x[i] = dp[i] - cp[i] * x[i + 1]
    return x


def _solve_cyclic(a, b, c, d):
    """Cyclic tridiagonal: row i reads a[i] x[i-1] + b[i] x[i] + c[i] x[i+1] (indices mod n)."""
    n = len(d)
    if n == 1:
        return [d[0] / (a[0] + b[0] + c[0])]
    if n == 2:
        # [b0, a0 + c0; a1 + c1, b1]
        m00, m01, m10, m11 = b[0], a[0] + c[0], a[1] + c[1], b[1]
        det = m00 * m11 - m01 * m10
        return [(d[0] * m11 - m01 * d[1]) / det, (m00 * d[1] - m10 * d[0]) / det]
    gamma = -b[0]
    bb = list(b)
    bb[0] = b[0] - gamma
    bb[-1] = b[-1] - c[-1] * a[0] / gamma
    x = _solve_tridiagonal(a, bb, c, d)
    u = [0.0] * n
    u[0], u[-1] = gamma, c[-1]
    z = _solve_tridiagonal(a, bb, c, u)
    fact = (x[0] + a[0] * x[-1] / gamma) / (1.0 + z[0] + a[0] * z[-1] / gamma)
    return [x[i] - fact * z[i] for i in range(n)]


class Spline:
    """Scalar C2 cubic spline through keys; periodic with `period` when given."""

    def __init__(self, times, values, period=None):
        self.t = list(times)
        self.y = list(values)
        self.period = period
        n = len(self.t)
        if n == 1:
            self.m = [0.0]
            return
        if period is not None:
            h = [((self.t[(i + 1) % n] + (period if i == n - 1 else 0.0)) - self.t[i])
                 for i in range(n)]
            a, b, c, d = [], [], [], []
            for i in range(n):
                hp, hn = h[i - 1], h[i]
                yp, yn = self.y[i - 1], self.y[(i + 1) % n]
                a.append(hp)
                b.append(2.0 * (hp + hn))
                c.append(hn)
                d.append(6.0 * ((yn - self.y[i]) / hn - (self.y[i] - yp) / hp))
            self.m = _solve_cyclic(a, b, c, d)
            self.h = h
        else:
            h = [self.t[i + 1] - self.t[i] for i in range(n - 1)]
            a, b, c, d = [0.0], [1.0], [0.0], [0.0]
            for i in range(1, n - 1):
                a.append(h[i - 1])
                b.append(2.0 * (h[i - 1] + h[i]))
                c.append(h[i])
                d.append(6.0 * ((self.y[i + 1] - self.y[i]) / h[i] -
                                (self.y[i] - self.y[i - 1]) / h[i - 1]))
            a.append(0.0)
            b.append(1.0)
            c.append(0.0)
            d.append(0.0)
            self.m = _solve_tridiagonal(a, b, c, d)
            self.h = h

    def __call__(self, t):
        n = len(self.t)
        if n == 1:
            return self.y[0]
        if self.period is not None:
            t = self.t[0] + (t - self.t[0]) % self.period
            i = n - 1
            for k in range(n - 1):
                if t < self.t[k + 1]:
                    i = k
                    break
            t0, h = self.t[i], self.h[i]
            y0, y1 = self.y[i], self.y[(i + 1) % n]
            m0, m1 = self.m[i], self.m[(i + 1) % n]
        else:
            t = min(max(t, self.t[0]), self.t[-1])
            i = n - 2
            for k in range(n - 1):
                if t <= self.t[k + 1]:
                    i = k
                    break
            t0, h = self.t[i], self.h[i]
            y0, y1 = self.y[i], self.y[i + 1]
            m0, m1 = self.m[i], self.m[i + 1]
        s = t - t0
        return (y0 + s * ((y1 - y0) / h - h * (2 * m0 + m1) / 6.0) + s * s * m0 / 2.0 +
                s * s * s * (m1 - m0) / (6.0 * h))
