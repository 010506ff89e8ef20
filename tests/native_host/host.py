"""Build and drive the C FMI host (fmi_host.c) from the tests: scripts in, values and log lines out."""

import os
import subprocess
import zipfile
from pathlib import Path

from tirefriction.fmi.interface import MODELS
from tirefriction.fmi.native import WARNINGS, fmi_headers_directory

HOST_SOURCE = Path(__file__).resolve().parent / "fmi_host.c"
# float-cast-overflow is not part of gcc's "undefined": a double cast to an integer it does not fit
SANITIZERS = (
    "-fsanitize=address,undefined,float-cast-overflow",
    "-fno-sanitize-recover=all",
    "-fno-omit-frame-pointer",
    "-g",
)
SANITIZER_ENVIRONMENT = {
    "ASAN_OPTIONS": "detect_leaks=1:halt_on_error=1:abort_on_error=0",
    "UBSAN_OPTIONS": "halt_on_error=1:print_stacktrace=1",
}


def compile_host(output: Path, compiler: str = "gcc", flags=()) -> Path:
    libraries = [] if compiler.endswith("mingw32-gcc") else ["-ldl"]
    subprocess.run(
        [
            compiler,
            "-std=c99",
            "-O1",
            *WARNINGS,
            *flags,
            "-I",
            str(fmi_headers_directory()),
            str(HOST_SOURCE),
            "-o",
            str(output),
            *libraries,
        ],
        check=True,
        capture_output=True,
        text=True,
    )
    return output


def unpack(fmu: Path, directory: Path) -> tuple:
    """Extract an FMU; returns (directory, guid)."""
    with zipfile.ZipFile(fmu) as archive:
        archive.extractall(directory)
    from fmpy import read_model_description

    return directory, read_model_description(str(directory / "modelDescription.xml")).guid


def reference(model: str, variable: str) -> int:
    """Value reference of a variable: its index in the declarations."""
    return [v.name for v in MODELS[model].variables].index(variable)


class Script:
    """A host script built from names instead of value references."""

    def __init__(self):
        self.lines = []
        self.models = {}  # instance -> model name
        self.instance = None

    def add(self, *words, expect: str | None = None):
        self.lines.append(" ".join((["expect", expect] if expect else []) + [str(w) for w in words]))
        return self

    def load(self, model: str, library: Path, guid: str):
        return self.add("load", model, library, guid)

    def new(self, instance: str, model: str, logging: int = 1):
        self.models[instance], self.instance = model, instance
        return self.add("new", instance, model, logging)

    def use(self, instance: str):
        self.instance = instance
        return self.add("use", instance)

    def vr(self, variable: str) -> int:
        return reference(self.models[self.instance], variable)

    def set(self, expect: str | None = None, **values):
        for name, value in values.items():
            variable = MODELS[self.models[self.instance]].variables[self.vr(name)]
            if variable.type == "Integer":
                self.add("seti", self.vr(name), int(value), expect=expect)
            else:
                self.add("set", self.vr(name), repr(float(value)), expect=expect)
        return self

    def initialize(self, start: float = 0.0, stop: float | None = None, **parameters):
        self.add("setup", repr(start), *([repr(stop)] if stop is not None else []))
        self.add("enter")
        self.set(**parameters)
        return self.add("exit")

    def copy(self, source: str, output: str, input_: str):
        return self.add("copy", source, reference(self.models[source], output), self.vr(input_))

    def get(self, *names):
        return self.add("get", *[self.vr(n) for n in names])

    def outputs(self):
        return self.get(*[v.name for v in MODELS[self.models[self.instance]].outputs])

    def text(self) -> str:
        return "\n".join(self.lines) + "\n"


def run(host, script: Script, environment: dict | None = None, prefix=()) -> subprocess.CompletedProcess:
    """Run a script; the host's exit status must be 0 (it fails loudly on any unexpected status)."""
    result = subprocess.run(
        [*prefix, str(host)],
        input=script.text(),
        capture_output=True,
        text=True,
        env=dict(os.environ, **(environment or {})),
        timeout=600,
    )
    assert result.returncode == 0, f"host failed ({result.returncode}):\n{result.stderr[-4000:]}"
    return result


def values(result: subprocess.CompletedProcess, instance: str | None = None) -> list:
    """The rows printed by "get", as lists of floats (of one instance, or all)."""
    rows = []
    for line in result.stdout.splitlines():
        words = line.split()
        if words and words[0] == "values" and instance in (None, words[1]):
            rows.append([float(w) for w in words[2:]])
    return rows


def log_lines(result: subprocess.CompletedProcess) -> list:
    return [line for line in result.stdout.splitlines() if line.startswith("log ")]
