"""A command of the command line interrupted as by Ctrl-C in a terminal."""

import os
import re
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path


def interrupted(arguments: list, started: str, cwd: Path, timeout: float = 120.0) -> tuple:
    """(exit code, stderr) of the command sent SIGINT, to its process group as a terminal's Ctrl-C
    does, once `started` (a regular expression) appears on its stderr (the command is at work)."""
    process = subprocess.Popen(
        [sys.executable, "-m", "tirefriction.cli", *map(str, arguments)],
        cwd=cwd,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
    )
    chunks = []

    def read():
        while character := process.stderr.read(1):
            chunks.append(character)

    reader = threading.Thread(target=read, daemon=True)
    reader.start()
    deadline = time.monotonic() + timeout
    while not re.search(started, "".join(chunks)):
        assert process.poll() is None, f"ended before it was interrupted: {''.join(chunks)}"
        assert time.monotonic() < deadline, f"did not start: {''.join(chunks)}"
        time.sleep(0.05)
    os.killpg(process.pid, signal.SIGINT)
    code = process.wait(timeout=60)
    reader.join(timeout=10)
    return code, "".join(chunks)
