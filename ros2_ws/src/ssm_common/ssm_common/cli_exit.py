"""How the command-line tools end: ``sys.exit(run_main(main))`` in their ``__main__``.

A reader that closes the pipe early (``scripts/bag check BAG | head``) is not an error of
the tool: it ends quietly with exit code 141 (128 + SIGPIPE, what a shell tool killed by
the signal reports) instead of a BrokenPipeError traceback.
"""
from __future__ import annotations

import os
import signal
import sys
from typing import Callable

EXIT_BROKEN_PIPE = 128 + signal.SIGPIPE


def run_main(main: Callable[[], int]) -> int:
    """``main()``'s exit code, or 141 when stdout's reader went away."""
    try:
        code = main()
        sys.stdout.flush()  # a late broken pipe shows here, not at interpreter exit
        return code
    except BrokenPipeError:
        # Python flushes stdout again at exit; point it at /dev/null so that flush is silent
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return EXIT_BROKEN_PIPE
