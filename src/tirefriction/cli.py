"""Command line.

tirefriction cosim SYSTEM.ssp --master M --step H --stop T [--parameters [c=]F.ssv] [--set c.v=x ...] --out F.csv
tirefriction fit --model M (--tir F.tir --load FZ | --mf B,C,D,E | --csv F.csv [--braking | --driving] | --road R)
    [--ssv F.ssv] [--png F.png] [--quiet]
tirefriction container SYSTEM.ssp --step H --out SYSTEM.fmu
tirefriction sweep SPEC.toml --out RESULTS.parquet [--system S.ssp] [--scheduler ADDRESS | --workers N]
    [--trajectories DIR] [--quiet]
tirefriction build [--out DIR] [--quiet]
tirefriction validate FMU_OR_FOLDER ... [--model NAME] [--cases DIR] [--rtol X] [--junit OUT.xml] [--verbose] [--quiet]
tirefriction reference-cases --out DIR [--quiet]

Exit codes: 0 done, 1 a sweep whose every run failed or an FMU that failed validation, 2 bad input (one line on stderr), 130
interrupted (Ctrl-C: one line on stderr; a sweep's results file keeps the runs done).
"""

import argparse
import math
import signal
import sys
import threading
from pathlib import Path

import numpy as np
from tqdm import tqdm

from . import __version__
from .cosim.masters import COUPLING_LIMIT, COUPLING_TOLERANCE, MASTERS, simulate, write_csv
from .cosim.process import exit_process
from .cosim.ssp_reader import component_of
from .cosim.ssv import read_ssv
from .cosim.system import CosimulationError, System
from .errors import TirefrictionError
from .tools.fit import RMS_WARNING
from .tools.roads import ROADS


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, exit code 2, no usage dump
        sys.stderr.write(f"{self.prog}: error: {message}\n")
        sys.exit(2)


def _assignment(text: str) -> tuple:
    name, sep, value = text.partition("=")
    if not sep or "." not in name:
        raise argparse.ArgumentTypeError(f"{text!r} is not component.variable=value")
    try:
        return name, float(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: {value!r} is not a number") from None


def _numbers(count: int):
    def parse(text: str) -> tuple:
        try:
            values = tuple(float(x) for x in text.split(","))
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not {count} numbers separated by commas") from None
        if len(values) != count:
            raise argparse.ArgumentTypeError(f"{text!r} is not {count} numbers separated by commas")
        return values

    return parse


def _named_number(text: str) -> tuple:
    name, sep, value = text.partition("=")
    try:
        if not sep:
            raise ValueError
        return name, float(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not NAME=NUMBER") from None


def _count(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a whole number") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"{text!r} must be at least 1")
    return value


def _slip_range(text: str) -> tuple:
    try:
        low, high, count = text.split(":")
        low, high, count = float(low), float(high), int(count)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not LO:HI:N") from None
    if not (-1.0 <= low < high <= 1.0 and count >= 2):
        raise argparse.ArgumentTypeError(f"{text!r}: need -1 <= LO < HI <= 1 and N >= 2")
    return low, high, count


def _bound(text: str) -> tuple:
    name, _, limits = text.partition("=")
    try:
        low, high = (float(x) for x in limits.split(":"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not NAME=LOW:HIGH") from None
    return name, (low, high)


def _parameter_file(text: str) -> tuple:
    component, sep, path = text.rpartition("=")
    return (component if sep else None), path


def _positive(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not (value > 0.0 and math.isfinite(value)):
        raise argparse.ArgumentTypeError(f"{text!r} must be > 0 and finite")
    return value


def parser() -> argparse.ArgumentParser:
    main = _Parser(prog="tirefriction", description="Tire friction FMUs: build them, co-simulate systems of them")
    main.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    commands = main.add_subparsers(dest="command", required=True, parser_class=_Parser)
    cosim = commands.add_parser("cosim", help="co-simulate an SSP system")
    cosim.add_argument("system", help="SSP file (e.g. dist/ssp/OneWheelBraking-LuGreLumped.ssp)")
    cosim.add_argument(
        "--master",
        choices=MASTERS,
        default="implicit",
        help="implicit (default): converged tire/wheel coupling with error control; jacobi and "
        "gauss-seidel: explicit, one pass per step (they go wrong at large steps for stiff "
        "tires, see docs/cosimulation.md)",
    )
    cosim.add_argument("--step", type=_positive, required=True, help="communication step [s]")
    cosim.add_argument("--stop", type=_positive, required=True, help="stop time [s]")
    cosim.add_argument(
        "--parameters",
        type=_parameter_file,
        action="append",
        default=[],
        metavar="[C=]FILE.ssv",
        help="an SSP parameter set applied to component C (default: the one component that has "
        "every parameter of the set); after the SSP's own bindings",
    )
    cosim.add_argument(
        "--set",
        type=_assignment,
        action="append",
        default=[],
        metavar="C.V=X",
        help="start value of a parameter or input, e.g. tire.sigma0=181.54 (wins over --parameters); "
        "system.v0=20: the car's initial speed (body and every wheel)",
    )
    cosim.add_argument(
        "--rtol", type=_positive, default=1e-4, help="implicit master: local error tolerance per step (default 1e-4)"
    )
    cosim.add_argument(
        "--coupling-tol",
        type=_positive,
        default=COUPLING_TOLERANCE,
        metavar="X",
        help="jacobi, gauss-seidel: warn when the coupling error estimate passes X of a signal's "
        f"size (default {COUPLING_TOLERANCE:g})",
    )
    cosim.add_argument(
        "--coupling-limit",
        type=_positive,
        default=COUPLING_LIMIT,
        metavar="X",
        help="jacobi, gauss-seidel: stop as diverged (exit 2) past X or when the estimate grows "
        f"(default {COUPLING_LIMIT:g})",
    )
    cosim.add_argument(
        "--no-coupling-check",
        action="store_true",
        help="jacobi, gauss-seidel: no coupling error estimate, no warning, no stop",
    )
    cosim.add_argument("--out", required=True, help="CSV file of every output at every step")
    cosim.add_argument("--quiet", action="store_true", help="no progress bar")
    container = commands.add_parser("container", help="export an SSP system as one container FMU")
    container.add_argument("system", help="SSP file")
    container.add_argument(
        "--step", type=_positive, required=True, help="fixed internal step of the container's Jacobi master [s]"
    )
    container.add_argument("--out", required=True, help="FMU file to write")
    sweep = commands.add_parser("sweep", help="run a sweep of an SSP system on Dask, results in Parquet")
    sweep.add_argument(
        "spec",
        help="sweep spec (TOML): system, master, step, stop and the values varied (see examples/sweep_braking.toml)",
    )
    sweep.add_argument("--out", required=True, help="Parquet file, one row per run; runs already in it are skipped")
    sweep.add_argument("--system", help="SSP file to sweep in place of the spec's system")
    sweep.add_argument("--scheduler", help="address of a running Dask scheduler (default: a LocalCluster here)")
    sweep.add_argument("--workers", type=_count, help="worker processes of the LocalCluster (default: one per core)")
    sweep.add_argument("--trajectories", help="folder for every run's outputs at every step, one Parquet file per run")
    sweep.add_argument("--quiet", action="store_true", help="no progress bar")
    fit = commands.add_parser("fit", help="fit a friction model's steady state to tire data")
    fit.add_argument("--model", required=True, help="Dahl, LuGreLumped, LuGreDistributed or MagicFormula")
    source = fit.add_mutually_exclusive_group(required=True)
    source.add_argument("--tir", help="a .tir file (Magic Formula 5.2/6.x), with --load")
    source.add_argument("--mf", type=_numbers(4), metavar="B,C,D,E", help="Magic Formula coefficients")
    source.add_argument("--csv", help="measured curve: columns slip, mu and optionally v [m/s]")
    source.add_argument("--road", help="road preset: " + ", ".join(ROADS))
    sense = fit.add_mutually_exclusive_group()
    sense.add_argument(
        "--braking",
        dest="braking",
        action="store_const",
        const=True,
        default=None,
        help="--csv: slip and mu are the magnitudes (>= 0) of a braking curve (read as s < 0, "
        "mu < 0); a file whose slips and mu are all >= 0 needs --braking or --driving",
    )
    sense.add_argument(
        "--driving",
        dest="braking",
        action="store_const",
        const=False,
        help="--csv: a driving curve, slip >= 0 and mu >= 0",
    )
    fit.add_argument(
        "--load",
        type=_positive,
        default=None,
        help="normal load Fz [N] of the data (the .tir's Magic Formula is evaluated there; default: "
        "the .tir's FNOMIN, 4000 for the other sources)",
    )
    fit.add_argument(
        "--speed",
        type=_positive,
        action="append",
        default=[],
        help="speed [m/s] of the generated data, repeat for a joint fit (default 20; .tir: LONGVL); "
        "--csv: the speed of rows without v",
    )
    fit.add_argument(
        "--slips",
        type=_slip_range,
        metavar="LO:HI:N",
        help="slips of the generated data, s < 0 braking (default -1:1:81 for --mf; -1:0:41 for "
        "--road; for --tir 81 across the file's slip range KPUMIN..KPUMAX, outside which slips are "
        "refused)",
    )
    fit.add_argument(
        "--free",
        type=lambda text: tuple(filter(None, text.split(","))),
        default=None,
        metavar="P1,P2",
        help="the parameters to fit (default: those the steady state determines)",
    )
    fit.add_argument(
        "--fix", type=_named_number, action="append", default=[], metavar="P=X", help="hold a parameter at a value"
    )
    fit.add_argument(
        "--bound",
        type=_bound,
        action="append",
        default=[],
        metavar="P=LO:HI",
        help="narrow a parameter's range (default: its FMU range, mu_c >= 0.05)",
    )
    fit.add_argument("--starts", type=_count, default=8, help="least-squares starts (default 8)")
    fit.add_argument("--seed", type=int, default=0, help="seed of the Latin-hypercube starts")
    fit.add_argument("--ssv", help="write the fitted parameter set (SSP 1.0 .ssv)")
    fit.add_argument("--png", help="write a plot of the data, the fitted curve and the residuals")
    fit.add_argument("--quiet", action="store_true", help="no progress bar over the least-squares starts")
    fit.epilog = (
        f"A fit whose RMS of mu is above {RMS_WARNING:.0%} of the data's peak |mu| gets a warning on "
        "stderr: the model does not follow the curve; so does a .tir fit whose fitted parameters end at a "
        "bound, and a .tir whose values were dropped or defaulted or whose slip stiffness is not positive at "
        "the load."
    )
    build = commands.add_parser("build", help="build every FMU and SSP system of the project")
    build.add_argument(
        "--out",
        type=Path,
        default=Path("dist"),
        help="output folder: python/, native/, ssp/ and roads/ inside (default: dist)",
    )
    build.add_argument(
        "--bind",
        action="append",
        default=[],
        metavar="ROAD",
        help="also write ssp/roads/OneWheelBraking-LuGreDistributed-ROAD[-native].ssp with the "
        "road's preset bound to the tire; repeatable (default: wet-asphalt)",
    )
    build.add_argument("--quiet", action="store_true", help="no progress bar")
    validate = commands.add_parser(
        "validate", help="check FMUs against the exact references of their model (exit 1 if one fails)"
    )
    validate.add_argument("fmus", nargs="+", type=Path, metavar="FMU", help="FMU files, or folders of them")
    validate.add_argument("--model", help="the model an FMU made elsewhere follows (default: its model identifier)")
    validate.add_argument("--cases", type=Path, help="a folder of reference cases (default: the package's)")
    validate.add_argument(
        "--rtol", type=_positive, help="the comparison's tolerance for every case (default: each case's)"
    )
    validate.add_argument("--junit", type=Path, metavar="OUT.xml", help="also write the results as JUnit XML")
    validate.add_argument("--verbose", action="store_true", help="a line for every check, passed ones too")
    validate.add_argument("--quiet", action="store_true", help="no progress bar")
    cases = commands.add_parser("reference-cases", help="write the reference cases anew (inputs, expected outputs)")
    cases.add_argument("--out", type=Path, required=True, help="the folder: one subfolder per model")
    cases.add_argument("--quiet", action="store_true", help="no progress bar")
    return main


def _bound_parameters(ssp: str, files: list) -> dict:
    """{"component.variable": value} of the --parameters files, in order."""
    values = {}
    for component, path in files:
        parameters = read_ssv(path)
        component = component_of(ssp, parameters, path, component)
        values.update({f"{component}.{name}": value for name, value in parameters.items()})
    return values


def _cosim(args) -> str:
    parameters = {**_bound_parameters(args.system, args.parameters), **dict(args.set)}
    system = System.from_ssp(args.system, parameters, stop_time=args.stop)
    try:
        result = simulate(
            system,
            args.master,
            args.step,
            args.stop,
            progress=not args.quiet,
            rtol=args.rtol,
            coupling_tolerance=args.coupling_tol,
            coupling_limit=args.coupling_limit,
            monitor=not args.no_coupling_check,
            on_warning=_warning,
        )
        write_csv(result, args.out)
    finally:
        system.free()
    return f"{args.out}: {len(result)} rows, {args.master} master, step {args.step:g} s"


def _warning(message: str):
    """One line on stderr, between the lines of a progress bar."""
    tqdm.write(f"tirefriction: warning: {message}", file=sys.stderr)


def _fit_data(args):
    """(the data of the fit's source, the defaults of the held parameters, the warning lines or '')."""
    from .tools import fit
    from .tools.tir import read_tir

    if args.csv and (len(args.speed) > 1 or args.slips):
        raise CosimulationError(
            "--csv: the file has its own slips and speeds (column v); --speed gives one speed "
            "for rows without v, and --slips does not apply"
        )
    if args.braking is not None and not args.csv:
        raise CosimulationError(
            f"--{'braking' if args.braking else 'driving'} applies to --csv (the other sources give signed slips)"
        )
    speeds = tuple(args.speed) or (20.0,)
    slips = {"slips": np.linspace(*args.slips)} if args.slips else {}
    load = args.load or 4000.0
    if args.csv:
        return fit.csv_data(args.csv, speed=speeds[0], Fn=load, braking=args.braking), {}, ""
    if args.mf:
        return fit.bcde_data(*args.mf, speeds=speeds, Fz=load, **slips), {}, ""
    if args.road:
        return fit.road_data(args.road, speeds, Fn=load, **slips), {}, ""
    tire = read_tir(args.tir)
    load = args.load or tire.coefficients["FNOMIN"]
    warnings = list(tire.warnings)
    if load > tire.max_load:
        warnings.append(
            f"--load {load:g} N is above FZMAX = {tire.max_load:g} N of {args.tir}: the force is that at FZMAX"
        )
    stiffness = fit.tir_slip_stiffness(tire, load)
    if not stiffness > 0.0:
        warnings.append(
            f"the slip stiffness of {args.tir} at Fz = {load:g} N, Kx/Fz = (PKX1 + PKX2*dfz)*exp(PKX3*dfz)"
            f" = {stiffness:.4g}, is not positive: its curve falls where it should rise"
        )
    # a MagicFormula fit holds what it does not fit at the file's values: they must make a valid FMU
    defaults = tire.fmu_parameters() if args.model == "MagicFormula" else {}
    model = fit.FRICTION_MODELS["MagicFormula"]
    problems = model.parameter_problems(dict(model.default_parameters(), **tire.fmu_parameters(), **dict(args.fix)))
    if problems and args.model == "MagicFormula":
        raise fit.FitError(
            f"{args.tir}: the file's own coefficients do not meet {problems[0]}: the MagicFormula FMU "
            "refuses them (hold another value with --fix, or fit another model to the file)"
        )
    lines = "".join(f"tirefriction: warning: {w}\n" for w in warnings)
    return fit.tir_data(tire, load, tuple(args.speed) or None, **slips), defaults, lines


def _fit(args) -> str:
    from .tools import fit

    data, defaults, warning = _fit_data(args)
    sys.stderr.write(warning)
    result = fit.fit(
        args.model,
        data,
        free=args.free,
        fixed=dict(args.fix),
        bounds=dict(args.bound),
        starts=args.starts,
        seed=args.seed,
        defaults=defaults,
        progress=not args.quiet,
    )
    for line in (result.rms_warning(), result.bound_warning() if args.tir else ""):
        if line:
            sys.stderr.write(f"tirefriction: {line}\n")
    lines = [result.table()]
    if args.ssv:
        lines.append(f"parameter set: {fit.write_fit_ssv(result, args.ssv)}")
    if args.png:
        lines.append(f"plot: {fit.plot_fits([result], args.png)}")
    return "\n".join(lines)


def _container(args) -> str:
    from .cosim.container import write_container_fmu

    if not Path(args.system).is_file():
        raise CosimulationError(f"{args.system}: no such file")
    return str(write_container_fmu(Path(args.system), Path(args.out), args.step))


def _build(args) -> str:
    import logging

    from .build import build_all

    logging.basicConfig(level=logging.WARNING, format="%(levelname)s: %(message)s")
    return "\n".join(map(str, build_all(args.out, tuple(args.bind) or ("wet-asphalt",), progress=not args.quiet)))


def _sweep(args) -> str:
    try:  # the extra "sweep": the other commands work without it
        import dask.distributed  # noqa: F401
        import pyarrow.parquet  # noqa: F401
    except ImportError:
        raise CommandError('sweeps need dask and pyarrow: pip install "tirefriction[sweep]"') from None
    from .tools.sweep import run_sweep
    from .tools.sweep_spec import SweepSpecError

    try:
        done = run_sweep(
            args.spec,
            args.out,
            scheduler=args.scheduler,
            workers=args.workers,
            trajectories=args.trajectories,
            progress=not args.quiet,
            system=args.system,
        )
    except SweepSpecError as error:
        raise CommandError(str(error)) from error
    summary = (
        f"{args.out}: {done['runs']} runs, {done['skipped']} done before, {done['ok']} ok, {done['failed']} failed"
    )
    if done["failed"] and not done["ok"]:
        raise RunsFailed(
            summary,
            f"every one of the {done['failed']} runs failed ({done['failure']}); their "
            f"status and message are in {args.out}",
        )
    if done["failed"]:
        sys.stderr.write(
            f"tirefriction: warning: {done['failed']} of {done['failed'] + done['ok']} runs failed "
            f"({done['failure']}); their status and message are in {args.out}\n"
        )
    return summary


def _fmu_files(paths: list) -> list:
    """The FMU files named, a folder standing for the .fmu files in it (CommandError if there are none)."""
    files = []
    for path in paths:
        if path.is_dir():
            found = sorted(path.glob("*.fmu"))
            if not found:
                raise CommandError(f"{path}: no .fmu file in this folder")
            files += found
        elif path.is_file():
            files.append(path)
        else:
            raise CommandError(f"{path}: no such file or folder")
    return files


def _validate(args) -> str:
    from .tools.validation.cases import SHIPPED
    from .tools.validation.report import text_report, write_junit
    from .tools.validation.validate import identify, open_fmu, read_model_cases, validate_isolated

    files = _fmu_files(args.fmus)
    models = []
    for path in files:  # every FMU identified and its case files read before any run
        model = identify(open_fmu(path), args.model)
        read_model_cases(args.cases or SHIPPED, model)
        models.append(model.name)
    if args.junit and (args.junit.is_dir() or not args.junit.parent.is_dir()):
        raise CommandError(f"--junit {args.junit}: not a file in an existing folder")
    reports = []
    for path, model in tqdm(list(zip(files, models)), desc="validate", unit="FMU", disable=args.quiet, leave=False):
        reports.append(validate_isolated(path, model, args.cases, args.rtol))
        tqdm.write(text_report(reports[-1], args.verbose))
    if args.junit:
        write_junit(reports, args.junit)
    failed = [r for r in reports if not r.passed]
    summary = f"{len(reports) - len(failed)} of {len(reports)} FMUs passed" + (
        f"; JUnit XML: {args.junit}" if args.junit else ""
    )
    if failed:
        raise RunsFailed(summary, f"{len(failed)} FMUs failed validation: {', '.join(str(r.path) for r in failed)}")
    return summary


def _reference_cases(args) -> str:
    from .tools.validation.cases import BAD_INPUT_FILE, builtin_cases
    from .tools.validation.regenerate import write_reference_cases

    with tqdm(total=len(builtin_cases()), desc="reference cases", unit="case", disable=args.quiet, leave=False) as bar:
        written = write_reference_cases(args.out, progress=lambda case: bar.update())
    cases = [path for path in written if not path.endswith(BAD_INPUT_FILE)]
    return f"{args.out}: {len(cases)} cases, {len(written) - len(cases)} bad-input files"


class CommandError(TirefrictionError):
    """A command that cannot run (exit code 2): the one-line reason."""


class RunsFailed(TirefrictionError):
    """A command that ran but whose every run failed (exit code 1): its output and the reason."""

    def __init__(self, output: str, reason: str):
        super().__init__(reason)
        self.output = output


COMMANDS = {
    "cosim": _cosim,
    "fit": _fit,
    "container": _container,
    "build": _build,
    "sweep": _sweep,
    "validate": _validate,
    "reference-cases": _reference_cases,
}
INTERRUPTED = 130  # the shell's code of a process ended by SIGINT (128 + 2)


def _interrupt(signum, frame):
    """SIGINT: remembered (an FMU may turn the KeyboardInterrupt into its own error) and raised."""
    _interrupt.received = True
    raise KeyboardInterrupt


def main(argv=None) -> int:
    """Run a command; errors are one line on stderr and exit code 2, an interruption (Ctrl-C) one
    line and exit code 130."""
    args = parser().parse_args(argv)
    in_main_thread = threading.current_thread() is threading.main_thread()
    previous = signal.signal(signal.SIGINT, _interrupt) if in_main_thread else None
    _interrupt.received = False
    try:
        print(COMMANDS[args.command](args))
    except KeyboardInterrupt:
        sys.stderr.write("tirefriction: interrupted\n")
        return INTERRUPTED
    except RunsFailed as failed:
        print(failed.output)
        sys.stderr.write(f"tirefriction: error: {failed}\n")
        return 1
    except (TirefrictionError, OSError) as error:
        if _interrupt.received:  # a pythonfmu FMU reports the interrupt as its own failure
            sys.stderr.write("tirefriction: interrupted\n")
            return INTERRUPTED
        sys.stderr.write(f"tirefriction: error: {error}\n")
        return 2
    except Exception:
        if _interrupt.received:  # the interrupt reached an FMU call, which failed with its own error
            sys.stderr.write("tirefriction: interrupted\n")
            return INTERRUPTED
        raise
    finally:
        if in_main_thread:
            signal.signal(signal.SIGINT, previous)
    return 0


def run():
    """Console entry point: main() and exit without library destructors (see exit_process)."""
    try:
        code = main()
    except SystemExit as done:  # argparse
        code = done.code
    exit_process(code if isinstance(code, int) else 2)


if __name__ == "__main__":
    run()
