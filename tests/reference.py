"""Independent references: exact solutions in 40-digit arithmetic (mpmath) and converged ODE solves.

Nothing here calls the package's numerics: the formulas are written out again from the equations.
"""
import mpmath as mp

mp.mp.dps = 40


def stribeck(vr, p):
    return p["mu_c"] + (p["mu_s"] - p["mu_c"]) * mp.exp(-abs(vr / p["v_s"]) ** p["alpha"])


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
        F = Fn * (p["sigma0"] * z_end + p["sigma1"] * (vr - a * z_end) + p["sigma2"] * vr)
        F_mean = Fn * (p["sigma0"] * z_mean + p["sigma1"] * (z_end - z) / h + p["sigma2"] * vr)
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
    return float(p["sigma0"] * z_mean + p["sigma1"] * z_dot_mean + p["sigma2"] * vr)
