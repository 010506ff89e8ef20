"""The friction laws as Python objects: the models without FMUs.

Each class stands for one friction FMU (the combined-slip LuGreLumped2D and LuGreDistributed2D too:
inputs v, v_y, omega, Fn; forces Fx, Fy and the aligning moment Mz).  Its keyword parameters are the FMU's, with the defaults,
bounds and checks of the one declaration in tirefriction.fmi.friction_laws, and its numbers are the
FMU's: the steady state, the exact step for held inputs and the force come from the same
functions (tirefriction.models).  Forces are in N, speeds in m/s and rad/s, times in s.

    law = LuGreLumped(sigma0=181.54)
    law.steady_force(np.linspace(-1.0, 0.0, 41), 20.0, Fn=4000.0)   # F [N] over braking slip
    law.simulate(times, v=20.0, omega=omega_samples, Fn=4000.0).F    # F [N] at each time

Signed slip s, as tirefriction fit uses it: s <= 0 braking, `v = speed`, `r*omega = v*(1 + s)`;
s > 0 driving, `r*omega = speed`, `v = r*omega*(1 - s)` (the longitudinal slip is |s|).
"""

import inspect
import numbers
import warnings
from pathlib import Path
from typing import TYPE_CHECKING, Any, ClassVar, NamedTuple

import numpy as np
from numpy.typing import ArrayLike

from .cosim.ssv import read_ssv
from .errors import TirefrictionError
from .fmi.interface import COMBINED_SLIP_MODELS, FRICTION_MODELS
from .models.kinematics import speeds_from_slip
from .tools.tir import read_tir

if TYPE_CHECKING:
    from .tools.fit import FitResult


class FrictionLawError(TirefrictionError, ValueError):
    """A parameter or input of a friction law that it refuses: the message names it and the bound or
    constraint it breaks."""


class Simulation(NamedTuple):
    """The result of FrictionLaw.simulate: the times [s]; F [N] at each time (at the start, then at
    the end of each step with that step's inputs); F_mean [N] over each step; the final state."""

    times: np.ndarray  # [s], as given
    F: np.ndarray  # [N] at each time: at the start, then at the end of each step with that step's inputs
    F_mean: np.ndarray  # [N] mean over each step [times[k], times[k + 1]] (one fewer than times)
    state: Any  # the law's state at times[-1]


class Forces(NamedTuple):
    """The forces of a combined-slip law: Fx, Fy [N] and the aligning moment Mz [N*m] (numbers, or
    arrays broadcast from the inputs)."""

    Fx: Any
    Fy: Any
    Mz: Any


class CombinedSlipSimulation(NamedTuple):
    """The result of CombinedSlipLaw.simulate: the times [s]; Fx, Fy [N] and Mz [N*m] at each time
    (at the start, then at the end of each step with that step's inputs); their means over each
    step (one fewer than times); the final state."""

    times: np.ndarray
    Fx: np.ndarray
    Fy: np.ndarray
    Mz: np.ndarray
    Fx_mean: np.ndarray
    Fy_mean: np.ndarray
    Mz_mean: np.ndarray
    state: Any


class Law:
    """A tire law with its parameters, as its FMU declares and checks them: the base of FrictionLaw
    (the longitudinal laws) and CombinedSlipLaw."""

    declaration: ClassVar[Any]  # the FMU declaration (tirefriction.fmi.variables.FMUModel)

    def __init_subclass__(cls, **kwargs) -> None:
        super().__init_subclass__(**kwargs)
        if "declaration" not in vars(cls):  # a family's base class (FrictionLaw, CombinedSlipLaw)
            return
        cls.__signature__ = inspect.Signature(
            [
                inspect.Parameter(p.name, inspect.Parameter.KEYWORD_ONLY, default=value)
                for p, value in zip(cls.declaration.parameters, cls.declaration.default_parameters().values())
            ]
        )

    def __init__(self, **parameters: float) -> None:
        """Keyword parameters of the FMU (the rest at the FMU's defaults), checked as the FMU checks
        them: its bounds and the constraints between them (mu_s >= mu_c, the Magic Formula's)."""
        declared = {p.name: p for p in self.declaration.parameters}
        for name, value in parameters.items():
            if name not in declared:
                raise FrictionLawError(
                    f"{type(self).__name__} has no parameter {name!r} (its parameters: {', '.join(declared)})"
                )
            if isinstance(value, bool) or not isinstance(value, numbers.Real):
                raise FrictionLawError(f"{type(self).__name__}: {name} = {value!r} must be a number")
        values = dict(self.declaration.default_parameters(), **parameters)
        problems = self.declaration.parameter_problems(values)
        if problems:
            raise FrictionLawError(f"{type(self).__name__}: {'; '.join(problems)}")
        self._parameters = {
            name: int(value) if declared[name].type == "Integer" else float(value) for name, value in values.items()
        }

    @property
    def parameters(self) -> dict:
        """{name: value} of every parameter (a copy)."""
        return dict(self._parameters)

    def replace(self, **changes: float) -> "Law":
        """The same law with some parameters changed (checked as in the constructor)."""
        return type(self)(**dict(self._parameters, **changes))

    def __repr__(self) -> str:
        defaults = self.declaration.default_parameters()
        changed = (f"{name}={value!r}" for name, value in self._parameters.items() if value != defaults[name])
        return f"{type(self).__name__}({', '.join(changed)})"

    def __eq__(self, other: object) -> bool:
        return type(other) is type(self) and other._parameters == self._parameters

    @classmethod
    def from_ssv(cls, path: str | Path, component: str = "tire", **changes: float) -> "Law":
        """The law with the parameters of an SSP parameter set (.ssv, as tirefriction build and fit
        write them), the others at their defaults, then changes.  Names may carry the component's
        prefix (`tire.sigma0`); those of other components (`wheel.J`) are left out."""
        values = {}
        for name, value in read_ssv(path).items():
            prefix, dot, bare = name.rpartition(".")
            if dot and prefix != component:
                continue
            if bare in values:
                raise FrictionLawError(f"{path}: {bare} is given twice (with and without the prefix {component}.)")
            values[bare] = value
        try:
            return cls(**dict(values, **changes))
        except FrictionLawError as error:
            raise FrictionLawError(f"{path}: {error}") from None

    def _checked_inputs(self, **inputs: ArrayLike) -> None:
        """Refuse inputs outside the FMU's declared input bounds (or not finite), naming the first."""
        for variable in self.declaration.inputs:
            values = np.asarray(inputs[variable.name], float)
            low = -np.inf if variable.min is None else variable.min
            high = np.inf if variable.max is None else variable.max
            bad = ~(np.isfinite(values) & (values >= low) & (values <= high))
            if bad.any():
                raise FrictionLawError(
                    f"{type(self).__name__}: input {variable.bound_violation(float(values[bad].flat[0]))}"
                )

    def _checked_numbers(self, **inputs: Any) -> None:
        """Refuse arrays where one state takes one value of each input (step, force)."""
        for name, value in inputs.items():
            if np.ndim(value) != 0:
                raise FrictionLawError(
                    f"{type(self).__name__}: {name} must be a number here (one state, one step); "
                    "simulate() and the steady_* methods take arrays"
                )

    def _checked_state(self, state: Any) -> None:
        """Refuse a state the law cannot have (as an FMU refuses it in fmi2SetFMUstate)."""
        try:
            valid = self.declaration.state_is_valid(self.declaration.state_to_json(state), self._parameters)
        except (TypeError, ValueError, AttributeError):
            valid = False
        if not valid:
            raise FrictionLawError(
                f"{type(self).__name__}: {state!r} is not a state of this law "
                "(one from initial_state(), step() or simulate())"
            )

    def initial_state(self) -> Any:
        """The state at rest, as the FMU starts: z = 0 (a PatchState of undeflected bristles for
        LuGreDistributed, the contact deflection u = 0 for MagicFormula, the three states 0 for
        LuGreLumped2D, two such patches for LuGreDistributed2D)."""
        return self.declaration.initial_state(self._parameters)

    def _checked_step(self, h: float) -> None:
        if not (h > 0.0 and np.isfinite(h)):
            raise FrictionLawError(f"{type(self).__name__}: the step h = {h!r} must be > 0 and finite")

    def _samples(self, times: ArrayLike, inputs: dict) -> tuple[np.ndarray, dict]:
        """(times, {input: one sample per time}) checked: the times finite and increasing, each input
        a number or one sample per time, inside the FMU's bounds."""
        times = np.asarray(times, float)
        if times.ndim != 1 or times.size == 0:
            raise FrictionLawError(f"times must be a 1-D array of at least one time, not of shape {times.shape}")
        steps = np.diff(times)
        if not (np.all(np.isfinite(times)) and np.all(steps > 0.0)):
            k = int(np.argmin(np.isfinite(times[1:]) & np.isfinite(times[:-1]) & (steps > 0.0)))
            raise FrictionLawError(
                f"times must be finite and increasing: times[{k + 1}] = {float(times[k + 1])!r} "
                f"after times[{k}] = {float(times[k])!r}"
            )
        samples = {}
        for name, values in inputs.items():
            values = np.asarray(values, float)
            if values.ndim > 1 or (values.ndim == 1 and values.size != times.size):
                raise FrictionLawError(
                    f"{name} has {values.size} samples for {times.size} times (give one per time, or a number)"
                )
            samples[name] = np.broadcast_to(values, times.shape)
        self._checked_inputs(**samples)
        return times, samples


class FrictionLaw(Law):
    """A longitudinal friction law: the base of Dahl, LuGreLumped, LuGreDistributed and
    MagicFormula.  `F = max(Fn, 0)*mu`, mu = F/Fn the law's normalized force; at rest
    (|v|, |omega| <= 1e-5) F = 0 and a step releases the state, as in the FMUs."""

    @classmethod
    def from_fit(cls, result: "FitResult", **changes: float) -> "FrictionLaw":
        """The law with the parameters of a fit (tirefriction.tools.fit.FitResult of this model), then changes."""
        if result.model != cls.declaration.name:
            raise FrictionLawError(
                f"a fit of {result.model}, not of {cls.declaration.name}: use {result.model}.from_fit"
            )
        return cls(**dict(cls.declaration.own_parameters(result.parameters), **changes))

    def wheel_speeds(self, slip: ArrayLike, speed: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """(v [m/s], omega [rad/s]) of signed slips at a speed [m/s], broadcast together: braking
        (s <= 0) `v = speed`, `r*omega = speed*(1 + s)`; driving (s > 0) `r*omega = speed`,
        `v = speed*(1 - s)`."""
        r = self._parameters["r"]
        return np.vectorize(lambda s, u: speeds_from_slip(abs(s), u, r, braking=s <= 0.0), otypes=[float, float])(
            slip, speed
        )

    def steady_mu_at(self, v: ArrayLike, omega: ArrayLike, Fn: ArrayLike) -> np.ndarray | float:
        """Steady mu = F/Fn [1] at held v [m/s], omega [rad/s] and load Fn [N] (arrays broadcast
        together; 0 where Fn <= 0): the FMU's steady state, e.g. `mu_c*sgn(vr)` for Dahl and
        `sigma0*z_ss + sigma2*vr`, `z_ss = vr/a`, for the lumped LuGre law (`vr = r*omega - v`)."""
        self._checked_inputs(v=v, omega=omega, Fn=Fn)
        steady, p = self.declaration.steady_state, self._parameters
        mu = np.vectorize(lambda a, b, load: steady(a, b, load, p) if load > 0.0 else 0.0, otypes=[float])
        return mu(v, omega, Fn)[()]

    def steady_mu(self, slip: ArrayLike, speed: ArrayLike, Fn: ArrayLike) -> np.ndarray | float:
        """Steady mu = F/Fn [1] at signed slips and speeds [m/s] (see wheel_speeds) and the load Fn [N],
        broadcast together."""
        return self.steady_mu_at(*self.wheel_speeds(slip, speed), Fn)

    def steady_force(self, slip: ArrayLike, speed: ArrayLike, Fn: ArrayLike) -> np.ndarray | float:
        """Steady `F = Fn*mu` [N] at signed slips and speeds [m/s] (see wheel_speeds) and the load Fn [N],
        broadcast together (0 where Fn <= 0); a number for numbers."""
        return (np.maximum(Fn, 0.0) * self.steady_mu(slip, speed, Fn))[()]

    def _step(self, state: Any, v: float, omega: float, Fn: float, h: float) -> tuple[Any, float]:
        state, means = self.declaration.step(state, {"v": v, "omega": omega, "Fn": Fn}, 0.0, h, self._parameters)
        return state, means["F_mean"]

    def _force(self, state: Any, v: float, omega: float, Fn: float) -> float:
        return self.declaration.evaluate(state, {"v": v, "omega": omega, "Fn": Fn}, 0.0, self._parameters)["F"]

    def step(self, state: Any, v: float, omega: float, Fn: float, h: float) -> tuple[Any, float]:
        """(the state after h [s], the mean force F_mean [N] over the step) with v [m/s], omega
        [rad/s] and Fn [N] held: the FMU's step, exact for held inputs at any h (e.g. lumped LuGre
        `z(h) = z0*exp(-a*h) + vr*h*phi1(a*h)`)."""
        self._checked_numbers(v=v, omega=omega, Fn=Fn, h=h)
        self._checked_inputs(v=v, omega=omega, Fn=Fn)
        self._checked_state(state)
        self._checked_step(h)
        return self._step(state, float(v), float(omega), float(Fn), float(h))

    def force(self, state: Any, v: float, omega: float, Fn: float) -> float:
        """`F = max(Fn, 0)*mu` [N] at a state and the inputs v [m/s], omega [rad/s], Fn [N]."""
        self._checked_numbers(v=v, omega=omega, Fn=Fn)
        self._checked_inputs(v=v, omega=omega, Fn=Fn)
        self._checked_state(state)
        return self._force(state, float(v), float(omega), float(Fn))

    def simulate(
        self, times: ArrayLike, v: ArrayLike, omega: ArrayLike, Fn: ArrayLike, state: Any = None
    ) -> Simulation:
        """Exact held-input steps over increasing times [s], from state (initial_state() if None).

        v [m/s], omega [rad/s], Fn [N]: a number or one sample per time; the sample at times[k] is
        held over [times[k], times[k + 1]], so the last sample is not used (but for F[0] of one time).
        Returns the force F [N] at each time (at the end of each step, with its inputs, as an FMU
        reports it), the step means F_mean [N] and the final state.
        """
        times, samples = self._samples(times, {"v": v, "omega": omega, "Fn": Fn})
        steps = np.diff(times)
        state = self.initial_state() if state is None else state
        self._checked_state(state)
        inputs = list(zip(*(samples[name].tolist() for name in ("v", "omega", "Fn"))))
        F, F_mean = np.empty(times.size), np.empty(steps.size)
        F[0] = self._force(state, *inputs[0])
        for k, h in enumerate(steps.tolist()):
            state, F_mean[k] = self._step(state, *inputs[k], h)
            F[k + 1] = self._force(state, *inputs[k])
        return Simulation(times, F, F_mean, state)


class Dahl(FrictionLaw):
    """Dahl friction: `dz/dt = vr*|w|**beta*sgn(w)`, `w = 1 - sigma0*z*sgn(vr)/mu_c` [m/s],
    `mu = sigma0*z`; steady `mu = mu_c*sgn(vr)`, `vr = r*omega - v` [m/s].  State: the bristle
    deflection z [m]."""

    declaration = FRICTION_MODELS["Dahl"]


class LuGreLumped(FrictionLaw):
    """Lumped LuGre friction: `dz/dt = vr - a*z`, `a = theta*sigma0*|vr|/g(vr) + kappa*|r*omega|` [1/s],
    `mu = sigma0*z + sigma1(vr)*dz/dt + sigma2*vr`, `g(vr) = mu_c + (mu_s - mu_c)*exp(-|vr/v_s|**alpha)`;
    steady `mu = sigma0*vr/a + sigma2*vr`.  State: the bristle deflection z [m]."""

    declaration = FRICTION_MODELS["LuGreLumped"]


class LuGreDistributed(FrictionLaw):
    """Distributed LuGre friction over a patch of length L [m] moving at `|r*omega|`:
    `dz/dt + |r*omega|*dz/dzeta = vr - a*z`, mu the pressure-weighted mean of
    `sigma0*z + sigma1(vr)*dz/dt`, plus `sigma2*vr`; steady (uniform pressure)
    `mu = sgn(vr)*(g/theta)*(1 + (Z/L)*(exp(-L/Z) - 1)) + sigma2*vr`, `Z = |r*omega|*g/(theta*sigma0*|vr|)`.
    State: the patch (tirefriction.models.distributed.PatchState)."""

    declaration = FRICTION_MODELS["LuGreDistributed"]


class MagicFormula(FrictionLaw):
    """Magic Formula pure-slip force with a relaxation length sigma [m]: `du/dt = vr - |v|*u/sigma`,
    `mu = Fx(kappa' = u/sigma, Fz)/Fz`, `Fx = Dx*sin(Cx*atan(Bx*kx - Ex*(Bx*kx - atan(Bx*kx)))) + SVx`;
    steady `kappa' = vr/|v|`.  State: the contact deflection u [m]."""

    declaration = FRICTION_MODELS["MagicFormula"]

    @classmethod
    def from_tir(cls, path: str | Path, **changes: float) -> "MagicFormula":
        """The law of a tire property file (.tir, MF 5.x or 6.x; r = its unloaded radius), then changes;
        what the reader drops or defaults is warned about (UserWarning), one line each."""
        tire = read_tir(path)
        for line in tire.warnings:
            warnings.warn(line, stacklevel=2)
        try:
            return cls(**dict(tire.fmu_parameters(), **changes))
        except FrictionLawError as error:
            raise FrictionLawError(f"{Path(path)}: {error}") from None


class CombinedSlipLaw(Law):
    """A combined-slip law: the base of LuGreLumped2D and LuGreDistributed2D.  Its inputs are v (the hub speed along the
    wheel heading), v_y (the hub's lateral speed, to the left), omega and Fn, in the axes of ISO 8855
    (the slip angle alpha = atan2(-v_y, |v|): alpha > 0 gives Fy > 0); Fx, Fy and Mz are max(Fn, 0)
    times the law's normalized ones; at rest (|v|, |v_y|, |omega| <= 1e-5) they are 0 and a step
    releases the state, as in the FMUs."""

    @staticmethod
    def _inputs(v: float, v_y: float, omega: float, Fn: float) -> dict:
        return {"v": v, "v_y": v_y, "omega": omega, "Fn": Fn}

    def steady_forces(self, v: ArrayLike, v_y: ArrayLike, omega: ArrayLike, Fn: ArrayLike) -> Forces:
        """Steady Fx, Fy [N] and Mz [N*m] at held v, v_y [m/s], omega [rad/s] and Fn [N] (arrays
        broadcast together; 0 where Fn <= 0): the FMU's steady state."""
        self._checked_inputs(**self._inputs(v, v_y, omega, Fn))
        steady, p = self.declaration.steady_state, self._parameters

        def forces(a, b, w, load):
            return (0.0, 0.0, 0.0) if load <= 0.0 else tuple(load * f for f in steady(a, b, w, load, p))

        return Forces(*(f[()] for f in np.vectorize(forces, otypes=[float] * 3)(v, v_y, omega, Fn)))

    def _step(self, state: Any, v: float, v_y: float, omega: float, Fn: float, h: float) -> tuple[Any, Forces]:
        state, means = self.declaration.step(state, self._inputs(v, v_y, omega, Fn), 0.0, h, self._parameters)
        return state, Forces(means["Fx_mean"], means["Fy_mean"], means["Mz_mean"])

    def _forces(self, state: Any, v: float, v_y: float, omega: float, Fn: float) -> Forces:
        out = self.declaration.evaluate(state, self._inputs(v, v_y, omega, Fn), 0.0, self._parameters)
        return Forces(out["Fx"], out["Fy"], out["Mz"])

    def step(self, state: Any, v: float, v_y: float, omega: float, Fn: float, h: float) -> tuple[Any, Forces]:
        """(the state after h [s], the means of Fx, Fy [N] and Mz [N*m] over the step) with the inputs
        held: the FMU's step, exact for held inputs at any h."""
        self._checked_numbers(v=v, v_y=v_y, omega=omega, Fn=Fn, h=h)
        self._checked_inputs(**self._inputs(v, v_y, omega, Fn))
        self._checked_state(state)
        self._checked_step(h)
        return self._step(state, float(v), float(v_y), float(omega), float(Fn), float(h))

    def forces(self, state: Any, v: float, v_y: float, omega: float, Fn: float) -> Forces:
        """Fx, Fy [N] and Mz [N*m] at a state and the inputs."""
        self._checked_numbers(v=v, v_y=v_y, omega=omega, Fn=Fn)
        self._checked_inputs(**self._inputs(v, v_y, omega, Fn))
        self._checked_state(state)
        return self._forces(state, float(v), float(v_y), float(omega), float(Fn))

    def simulate(
        self, times: ArrayLike, v: ArrayLike, v_y: ArrayLike, omega: ArrayLike, Fn: ArrayLike, state: Any = None
    ) -> CombinedSlipSimulation:
        """Exact held-input steps over increasing times [s], from state (initial_state() if None): each
        input a number or one sample per time, the sample at times[k] held over [times[k], times[k + 1]].
        Returns Fx, Fy, Mz at each time (at the end of each step, with its inputs, as an FMU reports
        them), their step means and the final state."""
        times, samples = self._samples(times, self._inputs(v, v_y, omega, Fn))
        state = self.initial_state() if state is None else state
        self._checked_state(state)
        inputs = list(zip(*(samples[name].tolist() for name in ("v", "v_y", "omega", "Fn"))))
        at = np.empty((times.size, 3))
        means = np.empty((times.size - 1, 3))
        at[0] = self._forces(state, *inputs[0])
        for k, h in enumerate(np.diff(times).tolist()):
            state, means[k] = self._step(state, *inputs[k], h)
            at[k + 1] = self._forces(state, *inputs[k])
        return CombinedSlipSimulation(times, *at.T, *means.T, state)


class LuGreLumped2D(CombinedSlipLaw):
    """Lumped 2D LuGre friction with the aligning moment: vr = (r*omega - v, -v_y), the coupled
    Stribeck function g(vr) of M_k = diag(mu_c, mu_c_y) and M_s = diag(mu_s, mu_s_y), the patch means
    `dz_i/dt = vr_i - (C_i + kappa_i*|r*omega|)*z_i` and the moment
    `dz_m/dt = -(C_y + 6*|r*omega|/L)*z_m - r*omega*z_y`; `Fx = Fn*(sigma0*z_x + sigma1(vr)*dz_x/dt +
    sigma2*vr_x)`, Fy alike, `Mz = Fn*(sigma0_y*z_m + sigma1_y(vr)*dz_m/dt)`.  State: (z_x, z_y, z_m)
    (tirefriction.models.lumped2d.Lumped2DState)."""

    declaration = COMBINED_SLIP_MODELS["LuGreLumped2D"]


class LuGreDistributed2D(CombinedSlipLaw):
    """Distributed 2D LuGre friction over a patch of length L [m] moving at `|r*omega|`: both
    deflection fields `dz_i/dt + |r*omega|*dz_i/dzeta = vr_i - C_i*z_i` with the coupled Stribeck
    rates of LuGreLumped2D; Fx, Fy the pressure-weighted means of `sigma0_i*z_i + sigma1_i(vr)*dz_i/dt`
    (plus `sigma2_i*vr_i`) times Fn, Mz their first moment about the patch centre along the wheel's
    x axis.  State: the two fields (tirefriction.models.distributed2d.Patch2DState)."""

    declaration = COMBINED_SLIP_MODELS["LuGreDistributed2D"]


LAWS = {law.declaration.name: law for law in (Dahl, LuGreLumped, LuGreDistributed, MagicFormula)}
"""{FMU name: its law class} of the longitudinal friction laws."""
COMBINED_SLIP_LAWS = {law.declaration.name: law for law in (LuGreLumped2D, LuGreDistributed2D)}
"""{FMU name: its law class} of the combined-slip laws."""
