"""Independent references: exact solutions in 40-digit arithmetic (mpmath) and converged ODE solves.

Nothing here calls the package's numerics: the formulas are written out again from the equations.
"""

import itertools
import math

import mpmath as mp
import numpy as np

mp.mp.dps = 40


def stribeck(vr, p):
    return p["mu_c"] + (p["mu_s"] - p["mu_c"]) * mp.exp(-(abs(vr / p["v_s"]) ** p["alpha"]))


def damping(vr, p):
    """The bristle damping sigma1*exp(-(vr/v_d)^2) (Olsson et al. 1998); v_d = 0: sigma1."""
    v_d = p.get("v_d", 0.0)
    return p["sigma1"] * mp.exp(-((mp.mpf(vr) / v_d) ** 2)) if v_d > 0 else mp.mpf(p["sigma1"])


def linear_held_step(z0, vr, a, h):
    """Exact z(h) and time-mean of z for dz/dt = vr - a*z (mpmath numbers)."""
    z0, vr, a, h = mp.mpf(z0), mp.mpf(vr), mp.mpf(a), mp.mpf(h)
    if a == 0:
        return z0 + vr * h, z0 + vr * h / 2
    z_ss = vr / a
    z_end = z_ss + (z0 - z_ss) * mp.exp(-a * h)
    z_mean = z_ss + (z0 - z_ss) * (1 - mp.exp(-a * h)) / (a * h)
    return z_end, z_mean


def lumped_run(inputs, p):
    """Exact lumped LuGre response to held inputs [(h, v, omega, Fn), ...] from z = 0.

    Returns a list of (z, F at the end, F_mean) per step, as floats.
    """
    z = mp.mpf(0)
    rows = []
    for h, v, omega, Fn in inputs:
        vr = mp.mpf(p["r"]) * omega - v
        a = p["theta"] * p["sigma0"] * abs(vr) / stribeck(vr, p) + p.get("kappa", 0) * abs(p["r"] * mp.mpf(omega))
        z_end, z_mean = linear_held_step(z, vr, a, h)
        F = Fn * (p["sigma0"] * z_end + damping(vr, p) * (vr - a * z_end) + p["sigma2"] * vr)
        F_mean = Fn * (p["sigma0"] * z_mean + damping(vr, p) * (z_end - z) / h + p["sigma2"] * vr)
        rows.append((float(z_end), float(F), float(F_mean)))
        z = z_end
    return rows


def dahl_run_beta1(inputs, p):
    """Exact Dahl (beta = 1) response: dz/dt = vr - sigma0*|vr|*z/mu_c, F = Fn*sigma0*z."""
    z = mp.mpf(0)
    rows = []
    for h, v, omega, Fn in inputs:
        vr = mp.mpf(p["r"]) * omega - v
        z_end, z_mean = linear_held_step(z, vr, p["sigma0"] * abs(vr) / p["mu_c"], h)
        rows.append((float(z_end), float(Fn * p["sigma0"] * z_end), float(Fn * p["sigma0"] * z_mean)))
        z = z_end
    return rows


def dahl_check_step(z0, z_end, h, vr, p):
    """Reference for one Dahl step of any beta, from the implicit solution of the ODE.

    With w = 1 - sgn(vr)*z/z_sat and k = sigma0*|vr|/mu_c, d|w|/dt = -k*|w|**beta, so the time to
    go from w0 to w is T(w) = integral from |w| to |w0| of dx / (k*x**beta) (40-digit quadrature).
    Newton on T(w) = h, started from the candidate z_end, gives the reference end value (the
    candidate only speeds up convergence); the step mean of z is the quadrature of z(w) dt/dw
    plus the time spent at saturation.  Returns (z_end reference, mean of z).
    """

    def quad(f, a, b):  # integrands ~ x**-beta over many decades: integrate in y = log(x)
        if a >= b:
            return mp.mpf(0)
        if a == 0:
            return mp.quad(f, [0, b])
        return mp.quad(lambda y: f(mp.exp(y)) * mp.exp(y), mp.linspace(mp.log(a), mp.log(b), 4))

    s, z_sat = mp.sign(vr), mp.mpf(p["mu_c"]) / p["sigma0"]
    k, beta = p["sigma0"] * abs(mp.mpf(vr)) / p["mu_c"], mp.mpf(p["beta"])
    w0 = 1 - s * mp.mpf(z0) / z_sat
    w_end = 1 - s * mp.mpf(z_end) / z_sat
    sign, a, b = mp.sign(w0), abs(w_end), abs(w0)
    T = quad(lambda x: 1 / (k * x**beta), a, b)
    for _ in range(30):  # Newton on T(|w|) = h from the candidate: dT/d|w| = -1/(k*|w|**beta)
        if a == 0 or abs(T - h) < mp.mpf(10) ** -35 * h:
            break
        a = max(a + (T - h) * k * a**beta, 0)
        T = quad(lambda x: 1 / (k * x**beta), a, b)
    if a > 0:
        T = mp.mpf(h)
    else:  # saturated: exactly for beta < 1; for beta >= 1 within rounding of z (|w| < 1e-16)
        a = 0 if beta < 1 else min(mp.mpf(1e-16), b)
        T = quad(lambda x: 1 / (k * x**beta), a, b)
        if T > h:
            return float("nan"), float("nan")

    def z_of(x):
        return s * z_sat * (1 - sign * x)

    integral = quad(lambda x: z_of(x) / (k * x**beta), a, b)
    integral += (h - T) * z_of(a)
    return float(z_of(a)), float(integral / h)


def distributed_steady_state(v, omega, p):
    """Closed-form steady F/Fn of the continuous patch (the issue's formula, in mpmath)."""
    vr = mp.mpf(p["r"]) * omega - v
    g = stribeck(vr, p)
    Z = abs(p["r"] * mp.mpf(omega)) * g / (p["theta"] * p["sigma0"] * abs(vr))
    L = p["L"]
    return float(mp.sign(vr) * (g / p["theta"]) * (1 + (Z / L) * (mp.exp(-L / Z) - 1)) + p["sigma2"] * vr)


def distributed_from_rest(t, v, omega, p):
    """F/Fn of the continuous patch at time t after held inputs are applied to z = 0.

    By characteristics z(zeta, t) = z_s*(1 - exp(-a0*min(t, zeta/c))); the patch integrals of
    z and of dz/dt = vr - a0*z - c*dz/dzeta are done by numerical quadrature.
    """
    vr = mp.mpf(p["r"]) * omega - v
    a0 = p["theta"] * p["sigma0"] * abs(vr) / stribeck(vr, p)
    c = abs(p["r"] * mp.mpf(omega))
    L = mp.mpf(p["L"])
    z_s = vr / a0

    def loaded_since_start(zeta):
        return c * t <= zeta

    def z(zeta):
        return z_s * (1 - mp.exp(-a0 * (t if loaded_since_start(zeta) else zeta / c)))

    def z_dot(zeta):  # dz/dt: vr - a0*z where the bristle was loaded since t = 0, else 0
        return vr - a0 * z(zeta) if loaded_since_start(zeta) else mp.mpf(0)

    front = min(c * t, L)
    points = [0, front, L] if 0 < front < L else [0, L]
    z_mean = mp.quad(z, points) / L
    z_dot_mean = mp.quad(z_dot, points) / L
    return float(p["sigma0"] * z_mean + damping(vr, p) * z_dot_mean + p["sigma2"] * vr)


class ExactPatch:
    """The continuous patch (uniform pressure) under held steps [(h, v, omega), ...] from rest, by
    characteristics: no grid, no package numerics.

    The belt has moved S(t) = integral of |r*omega| dt; the bristle at zeta at time t entered at the
    time when S = S(t) - zeta (or was in the patch at t = 0, at rest, if that is negative), and its
    deflection follows from z = 0 by the exact solution of dz/dt = vr - a*z over each held step
    since.  Patch integrals: Gauss-Legendre (20 points) between the kinks that the step boundaries
    leave in the profile, on pieces short enough that the exponential profile of each piece
    (rate a/c of the step it entered in) varies by at most e^2 over one; the step mean of F is the
    same quadrature in time between the moments that a kink leaves the patch.  Agrees with the
    closed forms to ~1e-15 (tests/test_distributed.py checks it on them).
    """

    NODES, WEIGHTS = np.polynomial.legendre.leggauss(20)

    def __init__(self, steps, p, rates=None, weight=None):
        """steps: [(h, v, omega)]; rates: (vr, a, c) arrays per step instead of the 1D model's (a
        field of the 2D patch); weight: the q of the patch integrals (default the pressure)."""
        self.p = p
        self.pressure = weight or PressureWeight(p)
        h, v, omega = (np.array(column, dtype=float) for column in zip(*steps))
        self.h = h
        if rates is None:
            self.vr = p["r"] * omega - v
            g = p["mu_c"] + (p["mu_s"] - p["mu_c"]) * np.exp(-(np.abs(self.vr / p["v_s"]) ** p["alpha"]))
            self.a = p["theta"] * p["sigma0"] * np.abs(self.vr) / g
            self.c = np.abs(p["r"] * omega)
        else:
            self.vr, self.a, self.c = (np.array(x, dtype=float) for x in rates)
        self.t = np.concatenate(([0.0], np.cumsum(h)))
        self.S = np.concatenate(([0.0], np.cumsum(self.c * h)))
        with np.errstate(divide="ignore", invalid="ignore"):
            self.kappa = np.where(self.c > 0.0, self.a / self.c, 0.0)

    def profile(self, zeta, k, tau):
        """z at positions zeta (array) at time t_k + tau, 0 <= tau <= h_k."""
        zeta = np.asarray(zeta, dtype=float)
        now = self.t[k] + tau
        belt = self.S[k] + self.c[k] * tau - zeta  # belt coordinate of the bristle at zeta
        entered = belt >= 0.0
        j = np.where(entered, np.searchsorted(self.S[: k + 1], belt, side="right") - 1, 0)
        with np.errstate(divide="ignore", invalid="ignore"):
            t_entry = np.where(entered, self.t[j] + (belt - self.S[j]) / self.c[j], 0.0)
        t_entry = np.where(np.isfinite(t_entry), t_entry, self.t[j])
        z = np.zeros_like(zeta)
        for i in range(int(j.min()) if j.size else k, k + 1):
            d = np.clip(np.minimum(self.t[i + 1], now) - np.maximum(self.t[i], t_entry), 0.0, None)
            x = self.a[i] * d
            with np.errstate(divide="ignore", invalid="ignore"):
                phi = np.where(x > 0.0, -np.expm1(-x) / x, 1.0)
            z = z * np.exp(-x) + self.vr[i] * d * phi
        return z

    def _pieces(self, k, tau):
        """Breakpoints in zeta and the profile rate of each piece."""
        L = self.p["L"]
        front = self.S[k] + self.c[k] * tau
        kinks = front - self.S[: k + 1]  # where the bristles at the leading edge at t_0..t_k are now
        edges = np.unique(np.concatenate(([0.0, L], kinks[(kinks > 0.0) & (kinks < L)], self.pressure.breaks)))
        mids = 0.5 * (edges[:-1] + edges[1:])
        belt = front - mids
        j = np.searchsorted(self.S[: k + 1], belt, side="right") - 1
        rate = np.where(belt >= 0.0, self.kappa[np.clip(j, 0, k)], 0.0)
        return edges, rate

    def patch_mean(self, k, tau):
        """(integral of q*z, integral of q'*z, z(L)) at t_k + tau (q: the pressure; uniform: 1/L)."""
        edges, rate = self._pieces(k, tau)
        points, weights = [], []
        for left, right, kappa in zip(edges[:-1], edges[1:], rate):
            m = int(np.ceil(max(kappa * (right - left) / 2.0, (right - left) / (self.p["L"] / 16)))) or 1
            cuts = np.linspace(left, right, m + 1)
            for a, b in itertools.pairwise(cuts):
                points.append(0.5 * (a + b) + 0.5 * (b - a) * self.NODES)
                weights.append(0.5 * (b - a) * self.WEIGHTS)
        points = np.concatenate(points)
        z = self.profile(np.concatenate((points, [self.p["L"]])), k, tau)
        weights = np.concatenate(weights)
        return (
            float(np.dot(z[:-1], weights * self.pressure.q(points))),
            float(np.dot(z[:-1], weights * self.pressure.dq(points))),
            float(z[-1]),
        )

    def force(self, k, tau=None):
        """F/Fn at t_k + tau (default: the end of step k)."""
        p = self.p
        tau = self.h[k] if tau is None else tau
        z_mean, z_slope_mean, z_exit = self.patch_mean(k, tau)
        vr = self.vr[k]
        # integral of q*dz/dt = vr - a*Z - c*integral of q*dz/dzeta, by parts (z(0) = 0)
        outflow = self.c[k] * (self.pressure.q(np.array([p["L"]]))[0] * z_exit - z_slope_mean)
        return p["sigma0"] * z_mean + float(damping(vr, p)) * (vr - self.a[k] * z_mean - outflow) + p["sigma2"] * vr

    def mean_force(self, k):
        """Mean of F/Fn over step k."""
        return self.time_mean(k, lambda tau: self.force(k, tau))

    def time_mean(self, k, value):
        """Mean over step k of value(tau) (F/Fn, or any patch integral at t_k + tau)."""
        h, c = self.h[k], self.c[k]
        exits = []
        if c > 0.0:  # a kink leaves the patch: F has a kink in time
            exits = (self.p["L"] - (self.S[k] - self.S[: k + 1])) / c
            for b in self.pressure.breaks:  # or crosses a kink of the pressure
                exits = np.concatenate((exits, (b - (self.S[k] - self.S[: k + 1])) / c))
        cuts = np.unique(np.concatenate(([0.0, h], [e for e in exits if 0.0 < e < h])))
        rate = self.a[k] + c * float(np.max(self.kappa[: k + 1])) + c * self.pressure.rate
        total = 0.0
        for left, right in itertools.pairwise(cuts):
            m = int(np.ceil(rate * (right - left) / 2.0)) or 1
            sub = np.linspace(left, right, m + 1)
            for a, b in itertools.pairwise(sub):
                taus = 0.5 * (a + b) + 0.5 * (b - a) * self.NODES
                total += 0.5 * (b - a) * sum(w * value(s) for w, s in zip(self.WEIGHTS, taus))
        return total / h


def smooth_history(h, duration, seed, r=0.3):
    """Held steps [(h, v, omega)]: v 5..25 m/s and slip within +-0.35, sums of sines of 0.5..4 Hz
    (the distributed patch's benchmark histories; r: the tire radius)."""
    rng = np.random.default_rng(seed)
    t = np.arange(round(duration / h)) * h
    f, phase = rng.uniform(0.5, 4.0, (2, 3)), rng.uniform(0.0, 2 * np.pi, (2, 3))
    v = 15.0 + 10.0 * np.mean(np.sin(2 * np.pi * f[0][:, None] * t + phase[0][:, None]), axis=0)
    slip = 0.35 * np.mean(np.sin(2 * np.pi * f[1][:, None] * t + phase[1][:, None]), axis=0)
    return [(h, a, a * (1 - s) / r) for a, s in zip(v, slip)]


def jump_history(h, duration, seed, hold, r=0.3):
    """Held steps [(h, v, omega)]: random v 2..30 m/s and slip -0.5..0.5, each held for `hold` seconds."""
    rng = np.random.default_rng(seed)
    every, steps = max(1, round(hold / h)), []
    for k in range(round(duration / h)):
        if k % every == 0:
            v, slip = rng.uniform(2.0, 30.0), rng.uniform(-0.5, 0.5)
        steps.append((h, v, v * (1 - slip) / r))
    return steps


class LengthenedPatch:
    """The continuous patch (uniform pressure) lengthened between two held steps, by characteristics:
    from rest on [0, L1], a first step (h1, v1, omega1) that renews the whole patch (|r*omega1|*h1 >= L1),
    then the patch is [0, L2], L2 > L1, and (v2, omega2) are held.  The new part (L1, L2] starts
    undeflected.  At tau into the second step the bristle at zeta entered in it (zeta < c2*tau:
    z = vr2*s*phi1(a2*s), s = zeta/c2), or was at zeta0 = zeta - c2*tau, with
    z(zeta0) = vr1*(zeta0/c1)*phi1(a1*zeta0/c1) (zeta0 < L1) or 0 (the new part), since relaxed:
    z = z(zeta0)*exp(-a2*tau) + vr2*tau*phi1(a2*tau).  Integrals by adaptive quadrature (scipy)."""

    def __init__(self, p, first, second, L1, L2):
        from scipy.integrate import quad

        self.quad, self.p, self.L1, self.L2 = quad, p, L1, L2
        (self.vr1, self.a1, self.c1), (self.vr2, self.a2, self.c2) = (
            self._rates(*speeds) for speeds in (first, second)
        )

    def _rates(self, v, omega):
        p = self.p
        vr = p["r"] * omega - v
        g = p["mu_c"] + (p["mu_s"] - p["mu_c"]) * math.exp(-(abs(vr / p["v_s"]) ** p["alpha"]))
        return vr, p["theta"] * p["sigma0"] * abs(vr) / g, abs(p["r"] * omega)

    @staticmethod
    def _loaded(vr, a, t):
        """z after t of slip vr from z = 0: vr*t*phi1(a*t)."""
        return vr * t * (-math.expm1(-a * t) / (a * t) if a * t > 0.0 else 1.0)

    def profile(self, zeta, tau):
        if zeta < self.c2 * tau:
            return self._loaded(self.vr2, self.a2, zeta / self.c2)
        zeta0 = zeta - self.c2 * tau
        z0 = self._loaded(self.vr1, self.a1, zeta0 / self.c1) if zeta0 < self.L1 else 0.0
        return z0 * math.exp(-self.a2 * tau) + self._loaded(self.vr2, self.a2, tau)

    def force(self, tau):
        """F/Fn at tau into the second step: sigma0*Z + sigma1*(vr - a*Z - c*z(L)/L) + sigma2*vr."""
        p, L = self.p, self.L2
        kinks = sorted(x for x in (self.c2 * tau, self.c2 * tau + self.L1) if 0.0 < x < L)
        z_mean = (
            self.quad(
                lambda zeta: self.profile(zeta, tau), 0.0, L, points=kinks or None, epsabs=0.0, epsrel=1e-13, limit=200
            )[0]
            / L
        )
        rate_mean = self.vr2 - self.a2 * z_mean - self.c2 * self.profile(L, tau) / L
        return p["sigma0"] * z_mean + float(damping(self.vr2, p)) * rate_mean + p["sigma2"] * self.vr2

    def mean_force(self, h):
        """Mean of F/Fn over [0, h] of the second step (kinks where the new part or the first step's
        material reaches the trailing edge)."""
        kinks = sorted(t for t in ((self.L2 - self.L1) / self.c2, self.L2 / self.c2) if 0.0 < t < h)
        return self.quad(self.force, 0.0, h, points=kinks or None, epsabs=0.0, epsrel=1e-12, limit=200)[0] / h


class PressureWeight:
    """The normal pressure q(zeta) [1/m] of the patch (integral 1) and q', written out from the
    definitions: 0 uniform, 1 parabolic 6*zeta*(L - zeta)/L^3, 2 trapezoidal (ramps of
    (1 - flat)*L/2, flat top), 3 exponential beta*exp(-beta*zeta/L)/(L*(1 - exp(-beta)))."""

    def __init__(self, p):
        self.kind, self.L = int(p.get("pressure", 0)), p["L"]
        self.flat, self.beta = p.get("flat", 0.5), p.get("pressure_rate", 0.0)
        self.ramp = 0.5 * (1.0 - self.flat) * self.L
        self.breaks = sorted({self.ramp, self.L - self.ramp}) if self.kind == 2 and self.ramp > 0.0 else []
        self.rate = self.beta / self.L if self.kind == 3 else 0.0

    def q(self, zeta):
        L = self.L
        if self.kind == 1:
            return 6.0 * zeta * (L - zeta) / L**3
        if self.kind == 2 and self.ramp > 0.0:
            return np.minimum(np.minimum(zeta, L - zeta) / self.ramp, 1.0) / (L - self.ramp)
        if self.kind == 3 and self.beta > 0.0:
            return self.beta * np.exp(-self.beta * zeta / L) / (L * -np.expm1(-self.beta))
        return np.full_like(zeta, 1.0 / L)

    def dq(self, zeta):
        L = self.L
        if self.kind == 1:
            return 6.0 * (L - 2.0 * zeta) / L**3
        if self.kind == 2 and self.ramp > 0.0:
            slope = 1.0 / (self.ramp * (L - self.ramp))
            return np.where(zeta < self.ramp, slope, np.where(zeta > L - self.ramp, -slope, 0.0))
        if self.kind == 3 and self.beta > 0.0:
            return -self.beta / L * self.q(zeta)
        return np.zeros_like(zeta)


class MomentWeight:
    """q(zeta)*(L/2 - zeta) [1], the weight of the first moment about the patch centre, and its
    derivative q'*(L/2 - zeta) - q; its integral by 40-digit quadrature."""

    def __init__(self, pressure):
        self.pressure, self.L = pressure, pressure.L
        self.breaks, self.rate = pressure.breaks, pressure.rate
        with mp.workdps(40):
            self.total = float(
                mp.quad(
                    lambda x: float(pressure.q(np.array([float(x)]))[0]) * (self.L / 2 - x), [0, *self.breaks, self.L]
                )
            )

    def q(self, zeta):
        return self.pressure.q(zeta) * (0.5 * self.L - zeta)

    def dq(self, zeta):
        return self.pressure.dq(zeta) * (0.5 * self.L - zeta) - self.pressure.q(zeta)


def coupled_decay_rates(vr_x, vr_y, p):
    """The decay rates C_x, C_y [1/s] of the coupled Stribeck function of Velenis et al. (2005),
    written out: g = |Mk^2 u|/|Mk u| + (|Ms^2 u|/|Ms u| - |Mk^2 u|/|Mk u|)*exp(-(|vr|/v_s)^gamma),
    C_i = theta*sigma0_i*|Mk^2 vr|/(g*mu_ci^2), Mk = diag(mu_c, mu_c_y), Ms = diag(mu_s, mu_s_y)."""
    speed = math.hypot(vr_x, vr_y)
    if speed == 0.0:
        return 0.0, 0.0
    u = np.array([vr_x, vr_y]) / speed
    kinetic, static = np.array([p["mu_c"], p["mu_c_y"]]), np.array([p["mu_s"], p["mu_s_y"]])
    kinetic_ratio = np.linalg.norm(kinetic**2 * u) / np.linalg.norm(kinetic * u)
    static_ratio = np.linalg.norm(static**2 * u) / np.linalg.norm(static * u)
    g = kinetic_ratio + (static_ratio - kinetic_ratio) * math.exp(-((speed / p["v_s"]) ** p["gamma"]))
    lam = p["theta"] * np.linalg.norm(kinetic**2 * np.array([vr_x, vr_y])) / g
    return lam * p["sigma0"] / p["mu_c"] ** 2, lam * p["sigma0_y"] / p["mu_c_y"] ** 2


class ExactPatch2D:
    """The continuous 2D patch under held steps [(h, v, v_y, omega), ...] from rest, by
    characteristics: each field is an ExactPatch with the coupled rates; Mz is the patch integral
    of q*x*(sigma0_y*z_y + sigma1_y*dz_y/dt + sigma2_y*vr_y), x = sgn(r*omega)*(L/2 - zeta)."""

    def __init__(self, steps, p):
        self.p = p
        h, v, v_y, omega = (np.array(column, dtype=float) for column in zip(*steps))
        vr_x, vr_y = p["r"] * omega - v, -v_y
        rates = np.array([coupled_decay_rates(x, y, p) for x, y in zip(vr_x, vr_y)])
        c = np.abs(p["r"] * omega)
        plain = list(zip(h, v, omega))
        pressure = PressureWeight(p)
        self.moment_weight = MomentWeight(pressure)
        self.x = ExactPatch(plain, p, (vr_x, rates[:, 0], c), pressure)
        self.y = ExactPatch(plain, p, (vr_y, rates[:, 1], c), pressure)
        self.moment = ExactPatch(plain, p, (vr_y, rates[:, 1], c), self.moment_weight)
        self.side = np.where(p["r"] * omega < 0.0, -1.0, 1.0)
        speed = np.hypot(vr_x, vr_y)
        v_d = p.get("v_d", 0.0)
        fade = np.exp(-((speed / v_d) ** 2)) if v_d > 0 else np.ones_like(speed)
        self.damping_x, self.damping_y = p["sigma1"] * fade, p["sigma1_y"] * fade

    @staticmethod
    def _integral(field, k, tau, sigma0, sigma1, sigma2, total):
        """sigma0*Z + sigma1*(vr*Q - a*Z - c*(q(L)*z(L) - integral of q'*z)) + sigma2*vr*Q."""
        z_mean, z_slope_mean, z_exit = field.patch_mean(k, tau)
        L = field.p["L"]
        outflow = field.c[k] * (field.pressure.q(np.array([L]))[0] * z_exit - z_slope_mean)
        vr = field.vr[k]
        return sigma0 * z_mean + sigma1 * (vr * total - field.a[k] * z_mean - outflow) + sigma2 * vr * total

    def _component(self, i, k, tau):
        p = self.p
        if i == 0:
            return self._integral(self.x, k, tau, p["sigma0"], self.damping_x[k], p["sigma2"], 1.0)
        if i == 1:
            return self._integral(self.y, k, tau, p["sigma0_y"], self.damping_y[k], p["sigma2_y"], 1.0)
        total = self.moment_weight.total
        return self.side[k] * self._integral(
            self.moment, k, tau, p["sigma0_y"], self.damping_y[k], p["sigma2_y"], total
        )

    def forces(self, k, tau=None):
        """(Fx/Fn, Fy/Fn, Mz/Fn) at t_k + tau (default: the end of step k)."""
        tau = self.x.h[k] if tau is None else tau
        return tuple(self._component(i, k, tau) for i in range(3))

    def mean_forces(self, k):
        """The means of (Fx/Fn, Fy/Fn, Mz/Fn) over step k (each on its own field's time pieces)."""
        fields = (self.x, self.y, self.y)
        return tuple(fields[i].time_mean(k, lambda tau, i=i: self._component(i, k, tau)) for i in range(3))
