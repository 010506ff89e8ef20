"""Co-simulation masters on fmpy's FMU2Slave API: Jacobi, Gauss-Seidel and an implicit master.

The implicit master makes stiff couplings (tire force <-> wheel speed) stable at large steps.
Each macro step it saves the FMU states, and solves for the inputs held over the step: an input
fed by an output named *_mean (a step mean, e.g. the tire's F_mean) takes that output's value at
the end of the step; any other input takes the mean of its source's values at the start and the
end of the step (trapezoidal coupling, second order in the step).  The interface equations
U = G(U) are solved by a quasi-Newton method (to 1e-10; an iteration that stagnates is accepted
below 1e-3 of the local error tolerance, as FMUs with error control inside are smooth only to
their tolerance): (I - dG/dU)^-1 from finite differences, kept from step to step and updated by
Broyden's rule in its inverse form (Sherman-Morrison, no linear solve), estimated afresh only
when the kept one fails to converge; the first iterate is predicted from the last step's.  The
local error of each macro step is estimated by comparing one step with two half steps (the half
steps are kept); where it exceeds the tolerance, or the iteration does not converge, the macro
step is split in halves (down to a limit, then an error).  The communication points stay those of
the macro step.
Overhead: the outputs are read and the inputs set with one call per FMU (system.Exchange), and the
components without connected inputs (the brake torque sources) step once per step, not once per
iteration.
"""
import math
from functools import partial

import numpy as np
from numpy.lib.recfunctions import unstructured_to_structured
from tqdm import tqdm

from .system import CosimulationError, Exchange, StepRefused, System

MASTERS = ("jacobi", "gauss-seidel", "implicit")
MAX_STEPS = 10_000_000  # the result array holds every step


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
        self.exchange = Exchange(system)
        self.sources = self.exchange.sources  # per connection, its source in the exchange's outputs
        self.means = np.array([c.carries_step_mean for c in system.connections], dtype=bool)
        # the local error is measured on the interface outputs that are states (v, omega, ...),
        # not on step means (F_mean), relative to their magnitude in the step (at least 1); it
        # depends on the FMU states and on the master's kept Jacobian and prediction only through
        # the converged iteration, so a restart from a saved state repeats the steps to 1e-10
        self.measured = np.unique(self.sources[~self.means])
        self.inverse = None  # (I - dG/dU)^-1, kept from step to step
        self.drift = np.zeros(len(system.connections))  # (U - its sources' values at t)/h of the last step
        self.halvings = 0  # macro-step halvings so far (diagnostics)
        targets = {c.target[0] for c in system.connections}
        self.driven = [name for name in system.components if name in targets]  # with connected inputs
        self.stepped = None  # the state from which every component has taken this step (then only the driven step again)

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
            self._converged_step(t, h, start)
            return 0.0
        initial = self.exchange.read()[self.measured]
        self._converged_step(t, h, start)
        coarse = self.exchange.read()[self.measured]
        self.system.set_state(start)
        self._converged_step(t, h / 2, start)
        self._converged_step(t + h / 2, h / 2)
        fine = self.exchange.read()[self.measured]
        scale = np.maximum(np.maximum(np.abs(initial), np.abs(fine)), 1.0)
        return float(np.max(np.abs(coarse - fine) / (3.0 * self.rtol * scale), initial=0.0))

    def _evaluate(self, state, start: np.ndarray, U: np.ndarray, t: float, h: float,
                  restore: bool = True) -> np.ndarray:
        """Roll back (unless the FMUs are at `state` already), step the components with the held
        inputs U, return G(U); start holds the sources' values at t.  The components without
        connected inputs take the same step whatever U is: once stepped from `state`, they stay."""
        system = self.system
        names = self.driven if self.stepped is state else None
        if restore:
            system.set_state(state, names)
        self.exchange.write(U)
        try:
            system.do_step(t, h, names=names)
        except StepRefused as refusal:  # e.g. iterates out of an FMU's input range
            raise _NotConverged(str(refusal)) from None
        self.stepped = state
        end = self.exchange.read()[self.sources]
        G = np.where(self.means, end, 0.5 * (start + end))
        if not np.all(np.isfinite(G)):
            raise _NotConverged("non-finite outputs")
        return G

    def _estimate_inverse(self, state, start, U, G, t, h) -> np.ndarray:
        """(I - dG/dU)^-1 with dG/dU by forward differences."""
        jacobian = np.zeros((U.size, U.size))
        for i in range(U.size):
            dU = 1e-7 * max(abs(U[i]), 1.0)
            perturbed = U.copy()
            perturbed[i] += dU
            jacobian[:, i] = (self._evaluate(state, start, perturbed, t, h) - G) / dU
        try:
            return np.linalg.inv(np.eye(U.size) - jacobian)
        except np.linalg.LinAlgError:
            raise _NotConverged("singular interface Jacobian") from None

    def _converged_step(self, t: float, h: float, state=None):
        """One step of h with converged inputs; state: the FMUs' state at t if one is saved."""
        saved = state is None
        if saved:
            state = self.system.get_state()
        self.stepped = None  # every component is at state
        start = self.exchange.read()[self.sources]
        try:
            if self.inverse is not None:
                try:
                    return self._solve(state, start, t, h, fresh_jacobian=False, at_state=True)
                except _NotConverged:
                    pass  # the kept Jacobian (or the prediction) may be stale: once more, fresh, from start
                self.drift[:] = 0.0
                return self._solve(state, start, t, h, fresh_jacobian=True, at_state=False)
            return self._solve(state, start, t, h, fresh_jacobian=True, at_state=True)
        finally:
            if saved:
                self.system.free_state(state)

    def _solve(self, state, start: np.ndarray, t: float, h: float, fresh_jacobian: bool, at_state: bool):
        """Quasi-Newton on U = G(U) with Broyden's update of (I - dG/dU)^-1 (Sherman-Morrison);
        leaves the FMUs at t + h, stepped with the converged U.  at_state: the FMUs are at state."""
        U = start + self.drift * h  # predicted from the last converged step
        G = self._evaluate(state, start, U, t, h, restore=not at_state)
        if fresh_jacobian:
            self.inverse = self._estimate_inverse(state, start, U, G, t, h)
            G = self._evaluate(state, start, U, t, h)  # leave the FMUs stepped with U
        inverse = self.inverse
        for _ in range(self.max_iterations):
            residual = G - U
            if np.all(np.abs(residual) <= self.tolerance * np.maximum(np.abs(U), 1.0)):
                self.drift = (U - start) / h
                return  # the last evaluation was at U
            dU = inverse @ residual
            G_new = self._evaluate(state, start, U + dU, t, h)
            # Broyden: dG/dU += r dU^T/(dU.dU), r = dG - (dG/dU) dU, so that (I - dG/dU) gains
            # u dU^T with u = -r/(dU.dU), and r = dG - dU + (I - dG/dU) dU = dG - dU + inverse^-1 dU
            change = G_new - G
            dot = dU @ dU
            if dot > 0.0:
                u = (dU - change - residual) / dot  # (I - dG/dU) dU = residual: the Newton equation
                inverse_u = inverse @ u
                denominator = 1.0 + dU @ inverse_u
                if abs(denominator) > 1e-12:
                    inverse -= np.outer(inverse_u, dU @ inverse) / denominator
            U, G = U + dU, G_new
        # FMUs with error control inside (the corner modules) are smooth in their inputs only to
        # their own tolerance: an iteration that stagnates is accepted where its error is far
        # below the local error tolerance of the macro step
        if self.rtol is not None and np.all(np.abs(G - U) <= 1e-3 * self.rtol * np.maximum(np.abs(U), 1.0)):
            self.drift = (U - start) / h
            return
        raise _NotConverged(f"residual {np.max(np.abs(G - U)):.3g} after {self.max_iterations} iterations")


def step_count(start_time: float, stop_time: float, step: float) -> int:
    """The number of steps of size step [s] from start_time to stop_time [s]; CosimulationError
    unless it is a positive whole number (to 1e-9) and at most MAX_STEPS."""
    if not (step > 0.0 and math.isfinite(step) and math.isfinite(stop_time)):
        raise CosimulationError(f"step {step!r} and stop time {stop_time!r} must be finite, step > 0")
    if (stop_time - start_time) / step > MAX_STEPS:
        raise CosimulationError(f"more than {MAX_STEPS:.0e} steps: use a larger step")
    steps = round((stop_time - start_time) / step)
    if steps < 1 or abs(start_time + steps * step - stop_time) > 1e-9 * max(1.0, abs(stop_time)):
        raise CosimulationError(f"stop time {stop_time!r} is not start time {start_time!r} plus a "
                                f"positive multiple of the step {step!r}")
    return steps


def simulate(system: System, master: str, step: float, stop_time: float, start_time: float = 0.0,
             progress: bool = False, rtol: float = 1e-4) -> np.ndarray:
    """Run a master with a fixed macro step; returns every output at every communication point
    as a structured array with fields "time" and "<component>.<output>"."""
    if master not in MASTERS:
        raise CosimulationError(f"unknown master {master!r} (choose from {', '.join(MASTERS)})")
    steps = step_count(start_time, stop_time, step)
    if master == "implicit":
        implicit = ImplicitMaster(system, rtol)
        advance, exchange = implicit.step, implicit.exchange
    else:
        advance = partial(jacobi_step if master == "jacobi" else gauss_seidel_step, system)
        exchange = Exchange(system)
    names = [f"{c}.{n}" for c, n in exchange.names]
    rows = np.empty((steps + 1, 1 + len(names)))
    rows[0, 0], rows[0, 1:] = start_time, exchange.read()
    for k in tqdm(range(1, steps + 1), disable=not progress, unit="step", desc=master):
        t = start_time + (k - 1) * step  # no accumulated drift
        advance(t, step)
        values = exchange.read()
        if not np.all(np.isfinite(values)):
            bad = [name for name, value in zip(names, values) if not math.isfinite(value)]
            raise CosimulationError(f"diverged at t = {t + step:g}: {', '.join(bad)} not finite")
        rows[k, 0], rows[k, 1:] = start_time + k * step, values
    return unstructured_to_structured(rows, np.dtype([("time", float)] + [(name, float) for name in names]))


def write_csv(result: np.ndarray, path) -> None:
    """CSV with a header of the field names and full double precision."""
    np.savetxt(path, np.column_stack([result[n] for n in result.dtype.names]), delimiter=",",
               header=",".join(result.dtype.names), comments="", fmt="%.17g")


class _NotConverged(Exception):
    pass
