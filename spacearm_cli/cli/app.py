"""The command line's app and what its commands share: error handling, kernel warm-up, planner options
from the scenario and the flags, comma-separated choices, and the help layout (plain metavars, one
canonical name per option); the arguments and options several commands take are in `cli.options`."""

from __future__ import annotations

import gc
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Annotated, Any

import typer

# typer's own click: usage errors, bad parameters, and the help that a bare `spacearm` prints
from typer._click.exceptions import ClickException, NoArgsIsHelpError
from typer.core import TyperCommand, TyperGroup
from typer.models import CommandFunctionType

from spacearm_cli.core.planning.registry import PLANNERS
from spacearm_cli.errors import OptionError, ScenarioError, SpacearmError, UnsupportedProblemError
from spacearm_cli.version import __version__

PLANNER_LIST = ", ".join(PLANNERS)


# Typer runs on its own copy of click (typer._click, not public): its contexts, parameters and help
# formatters are typed `Any` here.


def _argument_name(param: Any, usage: bool) -> str:
    """An argument as help shows it: its metavar (or its name in capitals), "..." when it takes several,
    in brackets on the usage line when it is optional. No Python type: the help text says what it is."""
    name = param.metavar or (param.name or "").upper()
    if usage and not param.required:
        name = f"[{name}]"
    return name + ("..." if param.nargs != 1 else "")


class Command(TyperCommand):
    """A command whose help reads as plain text: arguments as ``SCENARIO...`` on the usage line and in
    their rows (not ``{scenarios}...`` and ``<list[Path]>``), and each option under its canonical name.

    An option declared with several long names (``typer.Option("--max-iterations", "--max-iters")``)
    keeps the first: the others are older spellings, still accepted (rewritten to the first before
    parsing) but shown nowhere, so that help and error messages name only the canonical flag.
    """

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self.aliases: dict[str, str] = {}
        for param in self.params:
            if param.param_type_name == "option":
                canonical, *older = [o for o in param.opts if o.startswith("--")] or [""]
                self.aliases.update(dict.fromkeys(older, canonical))
                param.opts = [o for o in param.opts if o not in older]

    def invoke(self, ctx: Any) -> Any:
        """Run the command; an error it did not foresee (a bug) is one line naming a log file that holds
        the traceback, and exit code 3. Bad input (`SpacearmError`) that no command caught is one line
        and exit code 2; usage errors, Ctrl-C and `typer.Exit` pass through."""
        try:
            return super().invoke(ctx)
        except (typer.Exit, typer.Abort, ClickException, KeyboardInterrupt):
            raise
        except SpacearmError as exc:
            print_error(str(exc))
            raise typer.Exit(2) from None
        except Exception as exc:
            from spacearm_cli.report.files import write_crash_log

            log = write_crash_log(exc)
            print_error(
                f"internal error (a bug in spacearm, not in your input): {type(exc).__name__}: {exc}"
                f" — the traceback is in {log}; please report it with that file"
            )
            raise typer.Exit(3) from None

    def parse_args(self, ctx: Any, args: list[str]) -> list[str]:
        """Parse `args` with every older spelling of an option replaced by its canonical name. An empty
        value (``--out ""``, ``--out=``) is a usage error: it would mean "." or nothing, never what was
        meant."""
        options: list[Any] = [p for p in self.params if p.param_type_name == "option"]
        takes_value = {o for p in options if not p.is_flag for o in p.opts}
        rewritten: list[str] = []
        for i, arg in enumerate(args):
            if arg == "--":
                rewritten += args[i:]
                break
            name, eq, value = arg.partition("=")
            name = self.aliases.get(name, name)
            empty = (eq and not value.strip()) or (not eq and i + 1 < len(args) and not args[i + 1].strip())
            if name in takes_value and empty:
                raise typer.BadParameter(
                    "an empty value; give one, or leave the option out", ctx=ctx, param_hint=name
                )
            rewritten.append(name + eq + value if eq else name)
        return super().parse_args(ctx, rewritten)

    def collect_usage_pieces(self, ctx: Any) -> list[str]:
        """The usage line after the command's name: [OPTIONS], then the arguments as `_argument_name`."""
        pieces = [self.options_metavar] if self.options_metavar else []
        for param in self.get_params(ctx):
            if param.param_type_name == "argument":
                pieces.append(_argument_name(param, usage=True))
            else:
                pieces += param.get_usage_pieces(ctx)
        return pieces

    def format_options(self, ctx: Any, formatter: Any) -> None:
        """The Arguments and Options sections: an argument's row under its `_argument_name`."""
        arguments, options = [], []
        for param in self.get_params(ctx):
            record = param.get_help_record(ctx)
            if record is None:
                continue
            if param.param_type_name == "argument":
                arguments.append((_argument_name(param, usage=False), record[1]))
            else:
                options.append(record)
        for title, rows in (("Arguments", arguments), ("Options", options)):
            if rows:
                with formatter.section(title):
                    formatter.write_dl(rows)


class OneLineError(ClickException):
    """A usage error (unknown option, missing argument, bad value) as one line on stderr, "error: ...
    (spacearm plan -h for help)", rather than click's usage block; exit code 2 as bad input."""

    def __init__(self, exc: ClickException, ctx: Any) -> None:
        super().__init__(exc.format_message())
        self.exit_code = exc.exit_code
        self.ctx = getattr(exc, "ctx", None) or ctx

    def show(self, file: Any = None) -> None:
        hint = f" ({self.ctx.command_path} -h for help)" if self.ctx is not None else ""
        print_error(self.format_message() + hint)


def _one_line(exc: ClickException, ctx: Any) -> ClickException:
    """`exc` as a `OneLineError`; help asked for by giving no arguments stays as it is."""
    return exc if isinstance(exc, (OneLineError, NoArgsIsHelpError)) else OneLineError(exc, ctx)


class Group(TyperGroup):
    """The command group: every usage error of it or its commands becomes a `OneLineError`."""

    def make_context(self, info_name: Any, args: Any, parent: Any = None, **extra: Any) -> Any:
        try:
            return super().make_context(info_name, args, parent, **extra)
        except ClickException as exc:
            raise _one_line(exc, None) from None

    def invoke(self, ctx: Any) -> Any:
        try:
            return super().invoke(ctx)
        except ClickException as exc:
            raise _one_line(exc, ctx) from None


class App(typer.Typer):
    """A `typer.Typer` whose group is a `Group` and whose commands are `Command`s unless they name
    another class."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(cls=Group, **kwargs)

    def command(
        self, name: str | None = None, *, cls: type[TyperCommand] | None = None, **kwargs: Any
    ) -> Callable[[CommandFunctionType], CommandFunctionType]:
        return super().command(name, cls=cls or Command, **kwargs)


APP_SETTINGS: dict[str, Any] = {
    "context_settings": {"help_option_names": ["-h", "--help"]},
    "pretty_exceptions_show_locals": False,
    "rich_markup_mode": None,  # help texts are plain: "[s]" and "[default: ...]" print as written
}

app = App(
    name="spacearm",
    help=(
        "Plan collision-free motions for a multi-joint manipulator on a spacecraft (RRT + FABRIK, "
        "Xie et al. 2020) and benchmark inverse-kinematics solvers.\n\n"
        "Scenario files are YAML: lengths in metres, angles in degrees; `spacearm scenarios` lists the "
        "shipped ones, which the commands also take by name. Bad input exits with code 2."
    ),
    no_args_is_help=True,
    add_completion=True,  # --install-completion / --show-completion for bash, zsh, fish, PowerShell
    **APP_SETTINGS,
)


@contextmanager
def user_errors() -> Iterator[None]:
    """Turn a `SpacearmError` into one line on stderr and exit code 2 (no traceback)."""
    try:
        yield
    except SpacearmError as exc:
        print_error(str(exc))
        raise typer.Exit(2) from None


def worker_count(workers: int | None, local: bool = True) -> int:
    """The worker processes to start: `workers`, or the CPU count; local workers beyond the CPU count
    only share the CPUs (each run is CPU-bound) and cost memory, so they are capped, with a note."""
    from spacearm_cli.batch.executors import default_workers
    from spacearm_cli.report.tables import err_console

    cpus = default_workers()
    if workers is None:
        return cpus
    if local and workers > cpus:
        err_console.print(f"note: --workers {workers} on {cpus} CPUs: starting {cpus} worker processes")
        return cpus
    return workers


def print_error(message: str) -> None:
    """One line "error: ..." on stderr, the message as written (no markup, not wrapped)."""
    from spacearm_cli.report.tables import err_console, shown

    err_console.print(f"[bold red]error:[/] {shown(message, one_line=True)}", highlight=False, soft_wrap=True)


def warm_up_kernels(
    planners: list[str], floating: bool = False, ik: bool = False, shortcut: bool = True
) -> None:
    """Load (or, on the first run, compile) the numba kernels a command uses (`core.warmup`) before its
    timed work: one line when it has to compile (piped or not, with the time to expect), a spinner in a
    terminal while it loads, and the compile's time at the end. Once compiling has started, the groups
    that share nothing with the others (the verifier's) compile in a second process meanwhile."""
    import time

    from spacearm_cli.core.compile_clock import (
        cancel_when_compiling,
        compile_seconds,
        warming,
        when_compiling,
    )
    from spacearm_cli.core.warmup import (
        COLD_COMPILE_S,
        INDEPENDENT,
        Aside,
        groups_for,
        start_aside,
        warm_group,
    )
    from spacearm_cli.report.tables import err_console

    names = groups_for(planners, floating, ik, shortcut)
    aside = [name for name in names if name in INDEPENDENT] if len(names) > 1 else []
    helper: list[Aside] = []

    def notice() -> None:
        if aside:
            helper.append(start_aside(aside))
        expected = sum(COLD_COMPILE_S[name] for name in names if name not in aside)
        about = f"{expected:.0f} s" if expected < 120 else f"{expected / 60:.0f} min"
        err_console.print(
            f"compiling kernels for first use: about {about} on a 2-core machine, once "
            "(`spacearm warm-up` compiles them all ahead)",
            highlight=False,
            soft_wrap=True,
        )

    compiled = compile_seconds()
    t0 = time.perf_counter()
    when_compiling(notice)
    try:
        with err_console.status("loading kernels…"):
            for name in names:
                if name not in aside:
                    warm_group(name)
            cancel_when_compiling(notice)
            with warming():  # waiting for the helper is kernel time too (`timing.compile_s`)
                for child in helper:
                    child.join()  # whether it compiled them or died, they load (or compile) here
            for name in aside:
                warm_group(name)
    finally:
        cancel_when_compiling(notice)
        for child in helper:
            if child.process.is_alive():
                child.process.terminate()
    end_start_up()
    if compile_seconds() > compiled or helper:
        seconds = time.perf_counter() - t0
        err_console.print(f"compiled kernels in {seconds:.1f} s (cached for later runs)", highlight=False)


# The console script starts without garbage collection (`main`): importing numba, pydantic and the
# commands and loading the kernels creates some 200 000 objects that live until exit, and the collections
# that would run meanwhile (0.1-0.2 s of a plan) find almost nothing to free (about 1 % of them). The
# start-up ends when the command's kernels are loaded (`warm_up_kernels`, which every command that plans
# calls before planning); what exists then is frozen (`gc.freeze`): no later collection looks at it again.
# Commands that load no kernels (help, scenarios, schema, export-urdf) are short and run without.
_starting = False


def begin_start_up() -> None:
    """No garbage collection until `end_start_up` (the console script's start-up)."""
    global _starting
    _starting = True
    gc.disable()


def end_start_up() -> None:
    """The end of the start-up begun by `begin_start_up` (else nothing): freeze what exists, and collect
    garbage from here on."""
    global _starting
    if _starting:
        _starting = False
        gc.freeze()
        gc.enable()


# Command-line flags of planner options, to name the flag when its value cannot be used.
FLAGS = {
    "goal_bias": "--goal-bias",
    "time_limit": "--time-limit",
    "max_iterations": "--max-iterations",
    "goal_connect": "--goal-connect",
    "reaction_null_space": "--reaction-null-space",
    "shortcut": "--shortcut",
}


def planner_options_of(loaded: Any, algorithm: str | None, **overrides: Any) -> Any:
    """The planner options of `loaded` with the command line's `overrides` (None: not given), checked
    against the problem; a value the planner cannot take is one line naming the flag (exit 2)."""
    from spacearm_cli.core.planning.registry import planner_spec
    from spacearm_cli.scenario import planner_options

    name = algorithm or loaded.scenario.planner.algorithm
    try:
        options = planner_options(loaded.scenario, name, **overrides)
        planner_spec(name).validate(loaded.to_problem(), options)
    except (OptionError, UnsupportedProblemError) as exc:
        given = overrides.get(exc.option) is not None
        where = (
            FLAGS.get(exc.option, exc.option)
            if given
            else (f"planner.{exc.option}" if algorithm is None else "--algorithm")
        )
        message = str(exc).removeprefix(f"{exc.planner}: {exc.option}: ")
        raise ScenarioError(loaded.path, message, where) from None
    return options


def _version(value: bool) -> None:
    if value:
        typer.echo(f"spacearm {__version__}")
        raise typer.Exit()


@app.callback()
def _root(
    version: Annotated[
        bool, typer.Option("--version", callback=_version, is_eager=True, help="Print the version and exit.")
    ] = False,
) -> None:
    """spacearm: RRT + FABRIK motion planning for a space manipulator."""


def floats(text: str, name: str) -> list[float]:
    try:
        values = [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise typer.BadParameter(f"expected comma-separated numbers, got {text!r}", param_hint=name) from None
    if not values or any(not 0.0 <= v <= 1.0 for v in values):
        raise typer.BadParameter(f"every value must lie in [0, 1], got {text!r}", param_hint=name)
    return values


def choices(text: str | None, name: str, allowed: tuple[str, ...]) -> list[str]:
    """A comma-separated option's values, each one of `allowed` (empty when the option is not given)."""
    if text is None:
        return []
    values = [v.strip() for v in text.split(",") if v.strip()]
    bad = [v for v in values if v not in allowed]
    if bad or not values:
        raise typer.BadParameter(f"expected values from {', '.join(allowed)}, got {text!r}", param_hint=name)
    return list(dict.fromkeys(values))


def main() -> None:
    """Console-script entry point: the command starts without garbage collection (`begin_start_up`).

    On the way out, every object still alive is frozen (`gc.freeze`): the interpreter's exit then does
    not search numba's and pydantic's long-lived objects for reference cycles and free them one by one
    (0.3-0.6 s on the 2-core development machine once numba has loaded kernels). Nothing is left
    unwritten: the outputs are closed and the executors shut down by then, and the `atexit` handlers
    still run.
    """
    begin_start_up()
    try:
        app()
    finally:
        gc.freeze()
