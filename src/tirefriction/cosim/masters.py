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
import warnings
from collections.abc import Callable
from functools import partial

import numpy as np
from numpy.lib.recfunctions import unstructured_to_structured
from tqdm import tqdm

from ..errors import TirefrictionError
from .system import CosimulationError, Exchange, StepRefused, System

MASTERS = ("jacobi", "gauss-seidel", "implicit")
MAX_STEPS = 10_000_000  # the result array holds every step
# Jacobi and Gauss-Seidel: warn above this coupling error estimate, stop above the limit (of each
# signal's size; bench/cosim_masters.py and bench/vehicle_braking.py measure them against the true error)
COUPLING_TOLERANCE = 0.1
COUPLING_LIMIT = 0.55
COUPLING_WINDOW = 60  # steps


def jacobi_step(system: System, exchange: Exchange, t: float, h: float) -> np.ndarray:
    """All components step in parallel with the inputs from the outputs at t; returns the inputs
    held over the step (one value per connection)."""
    held = exchange.read()[exchange.sources]
    exchange.write(held)
    system.do_step(t, h)
    return held


def gauss_seidel_step(system: System, exchange: Exchange, t: float, h: float) -> np.ndarray:
    """Components step in SSP order, each with the newest outputs of the others; returns the
    inputs held over the step (one value per connection)."""
    held = np.empty(len(system.connections))
    for name in system.components:
        targets = exchange.targets_of[name]
        if targets.size:
            held[targets] = exchange.read()[exchange.sources[targets]]
            exchange.write(held, name)
        system.do_step(t, h, name)
    return held


class CouplingMonitor:
    """The coupling error of an explicit master, estimated at every communication step from what
    it has.  Per connection, the exchange error of a step is the input held over it against the
    mean over the step of its source, d = u_held - mean(y) (the mean: a *_mean output's value at
    the end of the step, any other output's mean of its values at the start and the end).  The
    estimate is its mean over the last `window` steps relative to the source's size,
        e = sum over the window of |d| / (window * size),
        size = max(the largest |y| before the window, the mean of |mean(y)| over the window),
    so that a single step's jump (a wheel locking) counts 1/window of a sustained oscillation, a
    signal growing from 0 is judged on the size it grows to, one that decays to 0 (a stopped
    car's force) on the size it had, and a divergence that begins with a spike does not hide
    behind the spike.  Only connections whose source has connected inputs of its own are watched:
    they close a loop, where an explicit master can go unstable (a source without inputs, like a
    brake torque profile, is only sampled).  An estimate above `tolerance` is warned of once;
    above `limit`, the run stops with CosimulationError (diverged), as it does above `tolerance`
    when the exchange error has grown in each of the last `growth_steps` steps, by `growth` times
    over them, changing its sign every step: an oscillating instability caught before it
    saturates.  bench/cosim_masters.py and bench/vehicle_braking.py measure the defaults against
    the true errors."""

    def __init__(
        self,
        tolerance: float = COUPLING_TOLERANCE,
        limit: float = COUPLING_LIMIT,
        window: int = COUPLING_WINDOW,
        growth: float = 10.0,
        growth_steps: int = 5,
        warn: Callable[[str], None] | None = None,
        stop: bool = True,
    ):
        if not (0 < growth_steps < window):
            raise ValueError(f"growth_steps = {growth_steps!r} must be within [1, window - 1 = {window - 1}]")
        self.tolerance, self.limit, self.window, self.warn = tolerance, limit, window, warn or _warn
        self.growth, self.growth_steps = growth, growth_steps
        self.stop = stop  # False: a divergence is only recorded (in diverged), the run goes on
        self.watched = np.zeros(0, dtype=int)

    def start(self, system: System, exchange: Exchange):
        """Watch a run of system from its start (the connections' order is the exchange's)."""
        fed = {c.target[0] for c in system.connections}
        self.watched = np.array([i for i, c in enumerate(system.connections) if c.source[0] in fed], dtype=int)
        self.names = [".".join(system.connections[i].target) for i in self.watched]
        self.sources = exchange.sources[self.watched]
        self.means = np.array([system.connections[i].carries_step_mean for i in self.watched], dtype=bool)
        self.largest_size = np.zeros(self.watched.size)  # the largest |y| so far
        ring = (self.window, self.watched.size)  # per step of the window, in slots k % window
        self.errors, self.sizes, self.sizes_before = np.zeros(ring), np.zeros(ring), np.zeros(ring)
        self.steps = 0
        self.largest = (0.0, 0.0, "")  # (estimate, time, signal) of the largest estimate so far
        self.warning = None  # the warning given, if any
        self.diverged = None  # the message of the first divergence, if any

    def observe(self, t: float, held: np.ndarray, start: np.ndarray, end: np.ndarray) -> float:
        """The estimate after the step that ended at t, from the inputs held over it (per
        connection) and every output at its start and its end; warns or raises as the class
        docstring says."""
        if not self.watched.size:
            return 0.0
        before, after = start[self.sources], end[self.sources]
        mean = np.where(self.means, after, 0.5 * (before + after))
        slot = self.steps % self.window
        size_before_window = self.sizes_before[slot].copy()  # the largest |y| up to window steps ago
        self.largest_size = np.maximum(self.largest_size, np.maximum(np.abs(before), np.abs(after)))
        self.errors[slot], self.sizes[slot], self.sizes_before[slot] = (
            held[self.watched] - mean,
            np.abs(mean),
            self.largest_size,
        )
        self.steps += 1
        size = np.maximum(size_before_window, self.sizes.sum(axis=0) / min(self.steps, self.window))
        estimates = np.abs(self.errors).sum(axis=0) / (self.window * np.where(size > 0.0, size, 1.0))
        worst = int(np.argmax(estimates))
        estimate = float(estimates[worst])
        if estimate > self.largest[0]:
            self.largest = (estimate, t, self.names[worst])
        if self.diverged is None:
            grown = np.flatnonzero(self._grown() & (estimates > self.tolerance))
            if estimate > self.limit or grown.size:
                which = worst if estimate > self.limit else int(grown[np.argmax(estimates[grown])])
                how = (
                    f"above the limit {self.limit:g}"
                    if estimate > self.limit
                    else f"its exchange error grown {self.growth:g} times in {self.growth_steps} steps, "
                    "changing sign every step"
                )
                self.diverged = (
                    f"diverged at t = {t:g}: {self.names[which]} coupling error estimate "
                    f"{estimates[which]:.3g} of its size, {how}"
                )
                if self.stop:
                    raise CosimulationError(self.diverged)
        if estimate > self.tolerance and self.warning is None:
            self.warning = (
                f"coupling error estimate {estimate:.3g} of its size at t = {t:g} on "
                f"{self.names[worst]}, above the tolerance {self.tolerance:g}"
            )
            self.warn(self.warning)
        return estimate

    def _grown(self) -> np.ndarray:
        """Per connection: whether its exchange error rose in magnitude in each of the last
        growth_steps steps, by at least growth times over them, changing its sign every step."""
        if self.steps <= self.growth_steps:
            return np.zeros(self.watched.size, dtype=bool)
        last = self.errors[[(self.steps - 1 - k) % self.window for k in range(self.growth_steps, -1, -1)]]
        magnitude = np.abs(last)
        return (
            np.all(magnitude[1:] > magnitude[:-1], axis=0)
            & (magnitude[-1] >= self.growth * magnitude[0])
            & np.all(last[1:] * last[:-1] < 0.0, axis=0)
        )


class CouplingWarning(UserWarning):
    """An explicit master's coupling error estimate passed its tolerance."""


def _warn(message: str):
    warnings.warn(message, CouplingWarning, stacklevel=4)


class ImplicitMaster:
    """Iterative implicit coupling with rollback (see the module docstring)."""

    def __init__(
        self,
        system: System,
        rtol: float = 1e-4,
        tolerance: float = 1e-10,
        max_iterations: int = 12,
        max_halvings: int = 8,
    ):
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
        self.stepped = (
            None  # the state from which every component has taken this step (then only the driven step again)
        )

    def step(self, t: float, h: float, halvings: int = 0):
        """Advance from t to t + h within the local error tolerance."""
        start = self.system.get_state()
        try:
            try:
                if self._local_error(t, h, start) <= 1.0:
                    return
            except _NotConverged as failure:
                if halvings >= self.max_halvings:
                    raise CosimulationError(
                        f"implicit master: no convergence at t = {t:g} with step {h:g} ({failure})"
                    ) from None
            if halvings >= self.max_halvings:
                raise CosimulationError(
                    f"implicit master: local error above rtol = {self.rtol:g} at t = {t:g} even with step {h:g}"
                )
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

    def _evaluate(
        self, state, start: np.ndarray, U: np.ndarray, t: float, h: float, restore: bool = True
    ) -> np.ndarray:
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
        raise CosimulationError(
            f"stop time {stop_time!r} is not start time {start_time!r} plus a positive multiple of the step {step!r}"
        )
    return steps


def simulate(
    system: System,
    master: str,
    step: float,
    stop_time: float,
    start_time: float = 0.0,
    progress: bool = False,
    rtol: float = 1e-4,
    coupling_tolerance: float = COUPLING_TOLERANCE,
    coupling_limit: float = COUPLING_LIMIT,
    monitor=True,
    on_warning: Callable[[str], None] | None = None,
) -> np.ndarray:
    """Run a master with a fixed macro step; returns every output at every communication point
    as a structured array with fields "time" and "<component>.<output>".  Jacobi and Gauss-Seidel
    watch their coupling error (CouplingMonitor: a CouplingWarning above coupling_tolerance,
    CosimulationError above coupling_limit or on growth; on_warning(message) replaces the
    CouplingWarning; monitor=False turns the check off, a CouplingMonitor replaces the default one
    and holds the largest estimate afterwards)."""
    if master not in MASTERS:
        raise CosimulationError(f"unknown master {master!r} (choose from {', '.join(MASTERS)})")
    steps = step_count(start_time, stop_time, step)
    if master == "implicit":
        implicit = ImplicitMaster(system, rtol)
        advance, exchange = implicit.step, implicit.exchange
    else:
        exchange = Exchange(system)
        advance = partial(jacobi_step if master == "jacobi" else gauss_seidel_step, system, exchange)
        if monitor is True:
            monitor = CouplingMonitor(coupling_tolerance, coupling_limit, warn=on_warning)
        if monitor:
            monitor.start(system, exchange)
    names = [f"{c}.{n}" for c, n in exchange.names]
    rows = np.empty((steps + 1, 1 + len(names)))
    values = exchange.read()
    rows[0, 0], rows[0, 1:] = start_time, values
    for k in tqdm(range(1, steps + 1), disable=not progress, unit="step", desc=master):
        t = start_time + (k - 1) * step  # no accumulated drift
        start = values
        held = advance(t, step)
        values = exchange.read()
        if not np.all(np.isfinite(values)):
            bad = [name for name, value in zip(names, values) if not math.isfinite(value)]
            raise CosimulationError(f"diverged at t = {t + step:g}: {', '.join(bad)} not finite")
        if monitor and master != "implicit":
            try:
                monitor.observe(t + step, held, start, values)
            except CosimulationError as error:
                raise CosimulationError(f"{master} master {error}; {_remedy(system, step)}") from None
        rows[k, 0], rows[k, 1:] = start_time + k * step, values
    return unstructured_to_structured(rows, np.dtype([("time", float)] + [(name, float) for name in names]))


def _remedy(system: System, step: float) -> str:
    """What to do about a diverged explicit master: the implicit master where every FMU can get
    and set its state, else a smaller step."""
    smaller = f"a smaller step than {step:g} s"
    if all(c.can_get_and_set_state for c in system.components.values()):
        return f"use --master implicit (error-controlled; every FMU here can get and set its state) or {smaller}"
    return f"use {smaller} (the implicit master needs FMUs that can get and set their state)"


def write_csv(result: np.ndarray, path) -> None:
    """CSV with a header of the field names and full double precision."""
    np.savetxt(
        path,
        np.column_stack([result[n] for n in result.dtype.names]),
        delimiter=",",
        header=",".join(result.dtype.names),
        comments="",
        fmt="%.17g",
    )


class _NotConverged(TirefrictionError):
    pass
