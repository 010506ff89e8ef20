"""Co-simulation masters on fmpy's FMU2Slave API: Jacobi, Gauss-Seidel and an implicit master.

The implicit master makes stiff couplings (tire force <-> wheel speed) stable at large steps.
Each macro step it saves the FMU states, and solves for the inputs held over the step: an input
fed by an output named *_mean (a step mean, e.g. the tire's F_mean) takes that output's value at
the end of the step; any other input takes the mean of its source's values at the start and the
end of the step (trapezoidal coupling, second order in the step).  The interface equations
U = G(U) are solved by Newton's method with a Jacobian estimated by finite differences and
refreshed by Broyden updates (to 1e-10; an iteration that stagnates is accepted below 1e-3 of
the local error tolerance, as FMUs with error control inside are smooth only to their tolerance).  The local error of each macro step is estimated by comparing one
step with two half steps (the half steps are kept); where it exceeds the tolerance, or the
iteration does not converge, the macro step is split in halves (down to a limit, then an error).
The communication points stay those of the macro step.
"""
import math
from functools import partial

import numpy as np
from tqdm import tqdm

from .system import CosimulationError, StepRefused, System

MASTERS = ("jacobi", "gauss-seidel", "implicit")
MAX_STEPS = 10_000_000  # the result array holds every step


def _check_finite(values: dict, t: float):
    bad = [f"{c}.{n}" for (c, n), v in values.items() if not math.isfinite(v)]
    if bad:
        raise CosimulationError(f"diverged at t = {t:g}: {', '.join(bad)} not finite")


def jacobi_step(system: System, t: float, h: float):
    """All components step in parallel with the inputs from the outputs at t."""
    system.feed_inputs(system.output_values())
    system.do_step(t, h)


def gauss_seidel_step(system: System, t: float, h: float):
    """Components step in SSP order, each with the newest outputs of the others."""
    for name in system.components:
        system.feed_inputs(system.output_values(), name)
        system.do_step(t, h, name)


class ImplicitMaster:
    """Iterative implicit coupling with rollback (see the module docstring)."""

    def __init__(self, system: System, rtol: float = 1e-4, tolerance: float = 1e-10,
                 max_iterations: int = 12, max_halvings: int = 8):
        self.system = system
        self.rtol = rtol  # local error per macro step, relative to each interface output's scale
        self.tolerance = tolerance  # convergence of the interface iteration
        self.max_iterations = max_iterations
        self.max_halvings = max_halvings
        self.targets = [c.target for c in system.connections]
        # the local error is measured on the interface outputs that are states (v, omega, ...),
        # not on step means (F_mean), relative to their magnitude in the step (at least 1); it
        # depends only on the FMU states, so a restart from a saved state repeats the same steps
        self.sources = sorted({c.source for c in system.connections if not c.carries_step_mean})
        self.jacobian = None  # dG/dU, kept from step to step
        self.halvings = 0  # macro-step halvings so far (diagnostics)

    def step(self, t: float, h: float, halvings: int = 0):
        """Advance from t to t + h within the local error tolerance."""
        start = self.system.get_state()
        try:
            try:
                if self._local_error(t, h, start) <= 1.0:
                    return
            except _NotConverged as failure:
                if halvings >= self.max_halvings:
                    raise CosimulationError(f"implicit master: no convergence at t = {t:g} with step "
                                            f"{h:g} ({failure})") from None
            if halvings >= self.max_halvings:
                raise CosimulationError(f"implicit master: local error above rtol = {self.rtol:g} at "
                                        f"t = {t:g} even with step {h:g}")
            self.halvings += 1
            self.system.set_state(start)
            self.step(t, h / 2, halvings + 1)
            self.step(t + h / 2, h / 2, halvings + 1)
        finally:
            self.system.free_state(start)

    def _local_error(self, t: float, h: float, start) -> float:
        """Step from the saved state `start` to t + h and return the local error estimate in units
        of the tolerance (0 without error control): one step of h, then from `start` again two of
        h/2, which are kept.  Second order: the half steps are about 3x more accurate than the
        difference, max over the measured outputs of |one - two| / (3 * rtol * scale)."""
        if self.rtol is None:
            self._converged_step(t, h)
            return 0.0
        initial = self.system.output_values()
        self._converged_step(t, h)
        coarse = self.system.output_values()
        self.system.set_state(start)
        self._converged_step(t, h / 2)
        self._converged_step(t + h / 2, h / 2)
        fine = self.system.output_values()
        return max(abs(coarse[s] - fine[s]) / (3.0 * self.rtol * max(abs(initial[s]), abs(fine[s]), 1.0))
                   for s in self.sources)

    def _evaluate(self, state, start_values: dict, U: np.ndarray, t: float, h: float) -> np.ndarray:
        """Roll back, step every component with the held inputs U, return G(U)."""
        system = self.system
        system.set_state(state)
        system.set_inputs(dict(zip(self.targets, U)))
        try:
            system.do_step(t, h)
        except StepRefused as refusal:  # e.g. iterates out of an FMU's input range
            raise _NotConverged(str(refusal)) from None
        end_values = system.output_values()
        G = np.array([end_values[c.source] if c.carries_step_mean
                      else 0.5 * (start_values[c.source] + end_values[c.source])
                      for c in system.connections])
        if not np.all(np.isfinite(G)):
            raise _NotConverged("non-finite outputs")
        return G

    def _estimate_jacobian(self, state, start_values, U, G, t, h) -> np.ndarray:
        jacobian = np.zeros((U.size, U.size))
        for i in range(U.size):
            dU = 1e-7 * max(abs(U[i]), 1.0)
            perturbed = U.copy()
            perturbed[i] += dU
            jacobian[:, i] = (self._evaluate(state, start_values, perturbed, t, h) - G) / dU
        return jacobian

    def _converged_step(self, t: float, h: float):
        state = self.system.get_state()
        start_values = self.system.output_values()
        try:
            if self.jacobian is not None:
                try:
                    return self._solve(state, start_values, t, h, fresh_jacobian=False)
                except _NotConverged:
                    pass  # the kept Jacobian may be stale: one more try with a fresh one
            return self._solve(state, start_values, t, h, fresh_jacobian=True)
        finally:
            self.system.free_state(state)

    def _solve(self, state, start_values: dict, t: float, h: float, fresh_jacobian: bool):
        """Quasi-Newton on U = G(U); leaves the FMUs at t + h, stepped with the converged U."""
        U = np.array([start_values[c.source] for c in self.system.connections])
        G = self._evaluate(state, start_values, U, t, h)
        if fresh_jacobian:
            self.jacobian = self._estimate_jacobian(state, start_values, U, G, t, h)
            G = self._evaluate(state, start_values, U, t, h)  # leave the FMUs stepped with U
        for _ in range(self.max_iterations):
            residual = G - U
            if np.all(np.abs(residual) <= self.tolerance * np.maximum(np.abs(U), 1.0)):
                return  # the last evaluation was at U
            try:
                dU = np.linalg.solve(np.eye(U.size) - self.jacobian, residual)
            except np.linalg.LinAlgError:
                raise _NotConverged("singular interface Jacobian") from None
            G_new = self._evaluate(state, start_values, U + dU, t, h)
            # Broyden update of dG/dU
            self.jacobian += np.outer(G_new - G - self.jacobian @ dU, dU) / (dU @ dU if dU @ dU > 0 else 1.0)
            U, G = U + dU, G_new
        # FMUs with error control inside (the corner modules) are smooth in their inputs only to
        # their own tolerance: an iteration that stagnates is accepted where its error is far
        # below the local error tolerance of the macro step
        if self.rtol is not None and np.all(np.abs(G - U) <= 1e-3 * self.rtol * np.maximum(np.abs(U), 1.0)):
            return
        raise _NotConverged(f"residual {np.max(np.abs(G - U)):.3g} after {self.max_iterations} iterations")


def simulate(system: System, master: str, step: float, stop_time: float, start_time: float = 0.0,
             progress: bool = False, rtol: float = 1e-4) -> np.ndarray:
    """Run a master with a fixed macro step; returns every output at every communication point
    as a structured array with fields "time" and "<component>.<output>"."""
    if master not in MASTERS:
        raise CosimulationError(f"unknown master {master!r} (choose from {', '.join(MASTERS)})")
    if not (step > 0.0 and math.isfinite(step) and math.isfinite(stop_time)):
        raise CosimulationError(f"step {step!r} and stop time {stop_time!r} must be finite, step > 0")
    if (stop_time - start_time) / step > MAX_STEPS:
        raise CosimulationError(f"more than {MAX_STEPS:.0e} steps: use a larger step")
    steps = round((stop_time - start_time) / step)
    if steps < 1 or abs(start_time + steps * step - stop_time) > 1e-9 * max(1.0, abs(stop_time)):
        raise CosimulationError(f"stop time {stop_time!r} is not start time {start_time!r} plus a "
                                f"positive multiple of the step {step!r}")
    if master == "implicit":
        advance = ImplicitMaster(system, rtol).step
    else:
        advance = partial(jacobi_step if master == "jacobi" else gauss_seidel_step, system)
    names = list(system.output_values())
    rows = np.zeros(steps + 1, dtype=[("time", float)] + [(f"{c}.{n}", float) for c, n in names])
    rows[0] = (start_time, *system.output_values().values())
    for k in tqdm(range(1, steps + 1), disable=not progress, unit="step", desc=master):
        t = start_time + (k - 1) * step  # no accumulated drift
        advance(t, step)
        values = system.output_values()
        _check_finite(values, t + step)
        rows[k] = (start_time + k * step, *values.values())
    return rows


def write_csv(result: np.ndarray, path) -> None:
    """CSV with a header of the field names and full double precision."""
    np.savetxt(path, np.column_stack([result[n] for n in result.dtype.names]), delimiter=",",
               header=",".join(result.dtype.names), comments="", fmt="%.17g")


class _NotConverged(Exception):
    pass
