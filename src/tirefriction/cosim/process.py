"""What the FMUs of a process share: the fmpy callbacks that route every log message to its
instance (one set for the whole process) and the exit without library destructors (pythonfmu)."""

import ctypes
import itertools
import os
import sys

from fmpy import calloc, free
from fmpy.fmi2 import (
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
)
from fmpy.logging import addLoggerProxy

STATUS = ("OK", "WARNING", "DISCARD", "ERROR", "FATAL", "PENDING")
_LOGS = {}  # instance name -> [(status, category, message), ...]
_NAMES = itertools.count(1)


def _route_log_message(component, instance_name, status, category, message):
    _LOGS.setdefault((instance_name or b"").decode(), []).append(
        (STATUS[status], (category or b"").decode(), (message or b"").decode())
    )


# fmpy's logger proxy keeps one Python logger for the whole process, so there is one set of
# callbacks that routes every message by instance name.  It lives as long as the process: an FMU
# that failed fatally cannot be freed and may still log when the process unloads it.
CALLBACKS = fmi2CallbackFunctions()
CALLBACKS.logger = fmi2CallbackLoggerTYPE(_route_log_message)
CALLBACKS.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
CALLBACKS.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
addLoggerProxy(ctypes.byref(CALLBACKS))


def unique_instance_name(name: str) -> tuple:
    """(an instance name not used before in this process, the list its log messages go to)."""
    unique = f"{name}#{next(_NAMES)}"
    return unique, _LOGS.setdefault(unique, [])


def exit_process(code: int):
    """Flush and end the process without running library destructors.

    pythonfmu 0.7's binaries tear down their embedded-Python bookkeeping when they are unloaded
    at exit, and with several pythonfmu FMUs loaded that sometimes corrupts the heap (seen as
    "corrupted double-linked list", exit code 134, after all work is done)."""
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(code)
