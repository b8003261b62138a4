"""Run every benchmark module and list their targets at the end.

From the repository root, with ``tools/env.sh`` sourced::

    python -m bench.run               # every module, in the order of MODULES
    python -m bench.run --only oml    # one module

Each module ``bench/<name>.py`` has ``run() -> list[Target]``; whatever it prints while it
runs (a table, for instance) appears under its heading, followed by its target lines.  The
output is markdown, so it can be pasted into a README as it is.  The exit status is 0 even
when a target is not met (this reports, it does not test), and 1 when a module raises.
"""

import argparse
import contextlib
import importlib
import os
import platform
import sys
import time
import traceback

# The benchmark modules, in the order they run: add a module here with one line.
MODULES = (
    "mechanics",
    "igrf",
    "oml",
    "ionosphere",
    "environment",
    "convergence",
    "electrodynamics",
    "loop",
    "closed_loop",
    "generalized_alpha",
    "deorbit",  # issue 18's deorbit targets, projected from 20 orbits at three altitudes (~4 min)
    "bag_chunks",
    "foxglove_view",
    "soak",  # last: twenty orbits through the graph (~7-11 min)
)


def _environment():
    """One line saying what was measured where."""
    try:
        import edt_sim_ros
        import numba
        core = f"edt_sim_ros from {os.path.dirname(edt_sim_ros.__file__)}, numba {numba.__version__}"
    except Exception as error:  # reported again, with its traceback, by the module that needs it
        core = f"edt_sim_ros not importable ({error})"
    return (f"Python {platform.python_version()}, {os.cpu_count()} CPUs "
            f"({platform.machine()}), {core}")


class _Counting:
    """A stdout wrapper that remembers whether anything was written through it."""

    def __init__(self, stream):
        self.stream = stream
        self.wrote = False

    def write(self, text):
        self.wrote = self.wrote or bool(text)
        return self.stream.write(text)

    def __getattr__(self, attribute):
        return getattr(self.stream, attribute)


def run_module(name):
    """Import and run ``bench.<name>``.

    Returns (targets, seconds, error text or None, whether the module printed anything).
    """
    out = _Counting(sys.stdout)
    start = time.perf_counter()
    try:
        with contextlib.redirect_stdout(out):
            module = importlib.import_module(f"bench.{name}")
            targets = list(module.run())
    except Exception:
        return [], time.perf_counter() - start, traceback.format_exc(), out.wrote
    return targets, time.perf_counter() - start, None, out.wrote


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m bench.run", description=__doc__.split("\n")[0])
    parser.add_argument("--only", metavar="NAME", choices=MODULES,
                        help="run only this module (one of: %(choices)s)")
    args = parser.parse_args(argv)
    names = [args.only] if args.only else list(MODULES)

    print("# Benchmarks")
    print()
    print(_environment())
    results = []
    for name in names:
        print()
        print(f"## {name}")
        print()
        sys.stdout.flush()
        targets, seconds, error, printed = run_module(name)
        results.append((name, targets, error))
        if printed:
            print()
        if error:
            print("```")
            print(error.rstrip())
            print("```")
            print(f"\n**{name} FAILED** after {seconds:.1f} s")
        else:
            for target in targets:
                print(f"- {target.line()}")
            print(f"\n({name}: {seconds:.1f} s)")
        sys.stdout.flush()

    print()
    print("## Targets")
    print()
    met = total = 0
    for name, targets, error in results:
        if error:
            print(f"- {name}: FAILED (raised; see above)")
        for target in targets:
            print(f"- {target.line()}")
            total += 1
            met += target.met
    failed = [name for name, _, error in results if error]
    print()
    summary = f"{met} of {total} targets met"
    if failed:
        summary += f"; {len(failed)} module(s) failed: {', '.join(failed)}"
    print(summary)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
