"""``python -m hardshock._cli ARGS...``: ``hardshock run ARGS...`` through the module (the CLI's
own run_command), or ``hardshock batch ARGS...`` for ``--batch ARGS...``; the child process of
``hardshock.run`` and ``hardshock.batch``."""
import sys

from ._native import core

if __name__ == "__main__":
    if sys.argv[1:2] == ["--batch"]:
        sys.exit(core.batch_command(sys.argv[2:]))
    sys.exit(core.run_command(sys.argv[1:]))
