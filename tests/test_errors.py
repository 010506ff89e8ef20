"""Every exception class of the package (not its warnings) derives from TirefrictionError, the one the
command line catches."""

import importlib
import inspect
import pkgutil

import tirefriction
from tirefriction.errors import TirefrictionError

SKIPPED = ("tirefriction.tools.sweep",)  # needs the extra "sweep"; imported below when it is there


def _modules():
    for info in pkgutil.walk_packages(tirefriction.__path__, "tirefriction."):
        if ".fmu_src" in info.name:
            continue
        try:
            yield importlib.import_module(info.name)
        except ImportError:
            assert info.name in SKIPPED, info.name


def test_every_exception_of_the_package_is_a_tirefriction_error():
    defined = [
        cls
        for module in _modules()
        for _, cls in inspect.getmembers(module, inspect.isclass)
        if issubclass(cls, Exception) and not issubclass(cls, Warning) and cls.__module__ == module.__name__
    ]
    assert len(defined) >= 15 and {cls.__name__ for cls in defined} >= {
        "CosimulationError",
        "BuildError",
        "SweepSpecError",
        "StepNotTaken",
    }
    assert [cls for cls in defined if not issubclass(cls, TirefrictionError)] == []
