"""Rebuilding the Python module must not break a process that imports it meanwhile.

usage: check_module_rebuild.py BUILD_DIR MODULE LINKED   (ctest python_module_rebuild)

MODULE is the installed extension (build/python/hardshock/_core*.so, the file the figure scripts
and PYTHONPATH=build/python import), LINKED the linker's output (the target file of the module's
library target). Removes LINKED, so that the module is linked again (as after a library change),
runs `cmake --build BUILD_DIR --target hardshock_python` and, all the while, starts a process
every 50 ms that loads MODULE, calls into it a second later and exits. Every such process must
load a complete module (the old one or the new one) and exit 0.

The bug this guards: pybind11's POST_BUILD `strip` rewrote the freshly linked module in place
(same inode). A process that had loaded it between the link and the strip lost its relocated
pages when strip truncated the file (the kernel drops even private copy-on-write pages of a
truncated file) and died with SIGSEGV, typically at exit, in the final garbage collection: the
figure scripts under ctest -j2, while the python_module test rebuilt the module beside them.
A process importing during the link itself found an empty file (ImportError).
Exit code 0 when every process loaded the module and exited 0, 1 otherwise.
"""
from __future__ import annotations

import os
import subprocess
import sys
import time

# loads the module from its path (no numpy, so that a process starts fast), exercises it after
# the rebuild has had time to replace the file, exits (garbage collection of the module's objects)
IMPORTER = r"""
import importlib.util, sys, time
try:
    spec = importlib.util.spec_from_file_location("hardshock._core", sys.argv[1])
    m = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(m)
except ImportError as e:
    print("import failed:", e, flush=True)
    sys.exit(3)
time.sleep(1.0)
assert len(m.config_schema()) > 10
assert "[system]" in m.resolve_config("", [])
"""

PERIOD = 0.05  # s between importers
MAX_IMPORTERS = 3000


def main(argv: list[str]) -> int:
    if len(argv) != 3:
        print(__doc__.strip().splitlines()[2], file=sys.stderr)
        return 2
    build, module, linked = argv
    if not os.path.isfile(module):
        print(f"check_module_rebuild: no module at {module} (build target hardshock_python)",
              file=sys.stderr)
        return 1
    os.remove(linked)
    env = dict(os.environ, PYTHONFAULTHANDLER="1")
    build_log = open(os.path.join(build, "check_module_rebuild.log"), "w")
    builder = subprocess.Popen(["cmake", "--build", build, "--target", "hardshock_python"],
                               stdout=build_log, stderr=subprocess.STDOUT)
    procs = []
    while builder.poll() is None and len(procs) < MAX_IMPORTERS:
        procs.append(subprocess.Popen([sys.executable, "-c", IMPORTER, module], env=env,
                                      stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True))
        time.sleep(PERIOD)
    # a few more after the build, which load the new module
    for _ in range(5):
        procs.append(subprocess.Popen([sys.executable, "-c", IMPORTER, module], env=env,
                                      stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True))
    rc_build = builder.wait()
    build_log.close()
    crashed, unloaded, other = [], [], []
    for p in procs:
        out, _ = p.communicate()
        if p.returncode == 0:
            continue
        (unloaded if p.returncode == 3 else crashed if p.returncode < 0 else other).append(
            (p.returncode, out))
    print(f"check_module_rebuild: {len(procs)} processes during the rebuild: "
          f"{len(crashed)} killed by a signal, {len(unloaded)} found no loadable module, "
          f"{len(other)} failed otherwise")
    for what, lst in (("killed", crashed), ("no module", unloaded), ("failed", other)):
        if lst:
            rc, out = lst[0]
            print(f"  first {what} (exit {rc}):\n    " + "\n    ".join(out.strip().splitlines()[:8]))
    if rc_build != 0:
        print(f"check_module_rebuild: the build failed (exit {rc_build}), see "
              f"{os.path.join(build, 'check_module_rebuild.log')}")
    return 0 if rc_build == 0 and not (crashed or unloaded or other) else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
