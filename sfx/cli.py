"""The ``sfx`` command (the package's console script).

    sfx run scenario=hook frame=B budget.time_s=30     # one run (Hydra overrides)
    sfx reproduce [--profile quick] [--only gamma]     # regenerate reports/
    sfx export results --out runs.parquet              # a table or OMPL benchmark logs
    sfx frames [hook ...] [--force] [--pictures]       # make the scenarios' frame tables
    sfx lab                                            # JupyterLab at the project root
    eval "$(sfx run --shell-completion install=bash)"  # tab completion of `sfx run`

Each subcommand is also a module: ``python -m sfx.run``, ``python -m sfx.reproduce``,
``python -m sfx.export``, ``python -m sfx.scenarios``.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Callable

COMMANDS: dict[str, str] = {
    "run": "one escape-energy run per Hydra job (sfx run --help)",
    "reproduce": "regenerate the reports (figures, tables, index) of a profile",
    "export": "export a result store as parquet/CSV or OMPL benchmark logs",
    "frames": "make the scenarios' frame tables under data/frames",
    "lab": "JupyterLab at the project root (the notebooks' .py files open as notebooks)",
}


def _run(args: list[str]) -> int:
    from sfx.run import cli

    sys.argv = ["sfx", *args]  # Hydra names the app (completion) after argv[0]
    cli(args, prog="sfx run")
    return 0


def _reproduce(args: list[str]) -> int:
    from sfx.reproduce import main

    return main(args, prog="sfx reproduce")


def _export(args: list[str]) -> int:
    from sfx.export import main

    return main(args)


def _frames(args: list[str]) -> int:
    from sfx.scenarios.__main__ import main

    return main(args)


def _lab(args: list[str]) -> int:
    from sfx.lab import main

    return main(args)


HANDLERS: dict[str, Callable[[list[str]], int]] = {
    "run": _run, "reproduce": _reproduce, "export": _export, "frames": _frames, "lab": _lab,
}


def usage() -> str:
    rows = "\n".join(f"  {name:<10} {text}" for name, text in COMMANDS.items())
    return f"usage: sfx <command> [arguments]\n\ncommands:\n{rows}\n\n{__doc__.strip()}\n"


def complete(line: str) -> tuple[str, str | None]:
    """Bash completion of ``sfx ...``: Hydra's script calls ``sfx -sc query=bash`` with
    the command line in ``COMP_LINE``. Returns ``(choices, None)`` for the subcommand
    word, or ``("", line)`` with the line to hand to Hydra's completion of ``sfx run``
    (``run`` dropped: Hydra strips only the app's name); ``("", None)``: nothing to offer
    (the shell completes file names)."""
    words = line.split()
    if len(words) <= 1 or (len(words) == 2 and not line.endswith(" ")):
        return " ".join(COMMANDS), None
    if words[1] != "run":
        return "", None
    rest = line.split(None, 2)[2] if len(words) > 2 else ""
    return "", f"sfx {rest}"


def main(argv: list[str] | None = None) -> int:
    args = sys.argv[1:] if argv is None else list(argv)
    if args[:1] in (["-sc"], ["--shell-completion"]):
        if not any(a.startswith("query=") for a in args):
            return _run(args)  # install=bash, uninstall=bash
        choices, line = complete(os.environ.get("COMP_LINE", "sfx "))
        if line is None:
            sys.stdout.write(choices + "\n")
            return 0
        os.environ["COMP_LINE"], os.environ["COMP_POINT"] = line, str(len(line))
        return _run(args)
    if not args or args[0] in ("-h", "--help", "help"):
        sys.stdout.write(usage())
        return 0
    cmd, rest = args[0], args[1:]
    if cmd not in HANDLERS:
        sys.stderr.write(f"error: unknown command {cmd!r}; commands are: "
                         f"{', '.join(COMMANDS)}\n\n{usage()}")
        return 2
    return HANDLERS[cmd](rest) or 0


if __name__ == "__main__":
    sys.exit(main())
