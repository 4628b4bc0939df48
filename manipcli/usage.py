"""Usage errors and help of the command line, the same form for every command and option.

A usage error (exit 2) is one line on standard error, then a pointer to the help::

    manip sweep: error: --vary jx=0:1:3: no joint named 'jx' in specs/fivebar_a.yaml (joints: j1, j2)
    Try 'manip sweep --help' for more information.

``manip COMMAND: error:``, then the option and the value at fault where there is one, then what is
wrong in the project's words: typer's own messages (and the Pydantic wording its parsing of
numbers and choices produces) are replaced by :func:`describe`. Commands raise
:class:`OptionError` for a value they refuse after parsing it.

The help lists each option with a metavariable (``--tol T``) and flags with none, instead of
the Python types typer shows (``<float>``, ``<bool>``, ``<list[str]>``), and the usage line
reads ``manip analyze [OPTIONS] FILE...``.

:class:`CommandGroup` and :class:`Command` are the typer classes of the application; they rely on the
vendored click of typer (``typer._click``), which typer does not re-export.
"""

from __future__ import annotations

import difflib
import inspect
import sys
from collections.abc import Sequence
from typing import Any, NoReturn

from typer._click.core import Context, Parameter
from typer._click.exceptions import (
    BadOptionUsage,
    BadParameter,
    ClickException,
    MissingParameter,
    NoArgsIsHelpError,
    NoSuchOption,
    UsageError,
)
from typer._click.globals import get_current_context
from typer.core import TyperArgument, TyperCommand, TyperGroup, TyperOption
from typer.exceptions import Abort, Exit

PROG = "manip"
"""The program's name in usage lines, messages and shell completion, however it was started
(``manip``, ``python -m manipcli``)."""

HELP_OPTIONS = ["-h", "--help"]


class OptionError(UsageError):
    """A value of an option (or argument) that a command refuses: ``flag`` as the user writes it
    (``--vary``), the ``value`` given (``None``: not shown, when the message names it or it is
    a combination of options), and what is wrong with it."""

    def __init__(self, flag: str, value: str | None, message: str):
        super().__init__(message, get_current_context(silent=True))
        self.flag = flag
        self.value = value


def command_path(ctx: Context | None) -> str:
    """``manip`` and the command of ``ctx``: ``manip sweep``."""
    names = []
    while ctx is not None and ctx.parent is not None:
        names.append(ctx.info_name or "")
        ctx = ctx.parent
    return " ".join([PROG, *reversed(names)])


def _one_line(text: Any) -> str:
    """``text`` on one line, its control characters escaped (a value may hold anything)."""
    s = str(text)
    return s if s.isprintable() else "".join(c if c.isprintable() else repr(c)[1:-1] for c in s)


def _flag(param: Parameter | None) -> str:
    """How a parameter is named in a message: its long option, else its first, else its metavariable."""
    if param is None:
        return ""
    if isinstance(param, TyperArgument):
        return _argument_name(param)
    longs = [o for o in param.opts if o.startswith("--")]
    return (longs or list(param.opts) or [param.name or ""])[0]


def _argument_name(param: TyperArgument) -> str:
    name = param.metavar or (param.name or "").upper()
    return f"{name}..." if param.nargs != 1 else name


def _choices(param: Parameter) -> list[str] | None:
    desc = getattr(param, "type_descriptor", None)
    choices = getattr(desc, "choices", None) if desc is not None else None
    if not choices:
        return None
    return [str(getattr(c, "value", c)) for c in choices]


def _suggest(value: str, candidates: Sequence[str]) -> str:
    """``; did you mean X?`` for the one candidate that ``value`` starts, else the closest one."""
    starting = [c for c in candidates if value and c.startswith(value)]
    close = starting if len(starting) == 1 else difflib.get_close_matches(value, list(candidates), n=1)
    return f"; did you mean {close[0]}?" if close else ""


def _value_problem(exc: BadParameter) -> tuple[str | None, str]:
    """The value refused by typer's parsing of an option, and why, in the project's words."""
    param = exc.param
    cause = exc.__cause__
    errors: list[dict[str, Any]] = []
    if cause is not None and hasattr(cause, "errors"):
        try:
            errors = list(cause.errors())
        except Exception:  # noqa: BLE001 - a message is still due without the details
            errors = []
    first = errors[0] if errors else {}
    value = first.get("input")
    shown = None if value is None or isinstance(value, (list, tuple)) else _one_line(value)
    choices = _choices(param) if param is not None else None
    if choices is not None:
        hint = _suggest(shown, choices) if shown is not None else ""
        return shown, f"must be one of {', '.join(choices)}{hint}"
    kind = str(first.get("type", ""))
    limits = first.get("ctx") or {}
    if kind == "greater_than_equal":
        return shown, f"must be at least {limits.get('ge')}"
    if kind == "greater_than":
        return shown, f"must be greater than {limits.get('gt')}"
    if kind == "less_than_equal":
        return shown, f"must be at most {limits.get('le')}"
    if kind == "less_than":
        return shown, f"must be less than {limits.get('lt')}"
    if kind.startswith("int_"):
        return shown, "not a whole number"
    if kind.startswith("float_"):
        return shown, "not a number"
    return shown, "not a valid value here"


def _long_options(ctx: Context | None) -> list[str]:
    if ctx is None:
        return []
    return sorted({o for p in ctx.command.get_params(ctx) for o in (*p.opts, *getattr(p, "secondary_opts", ())) if o.startswith("--")})


def describe(exc: ClickException) -> str:
    """The message of a usage error, after ``manip COMMAND: error:``."""
    ctx = getattr(exc, "ctx", None)
    if isinstance(exc, OptionError):
        where = exc.flag if exc.value is None else f"{exc.flag} {_one_line(exc.value)}"
        return f"{where}: {exc.message}" if where else exc.message
    if isinstance(exc, MissingParameter):
        param = exc.param
        if isinstance(param, TyperArgument):
            return f"no {_argument_name(param).removesuffix('...')} given"
        if isinstance(param, TyperOption):
            metavar = f" {param.metavar}" if param.metavar else ""
            return f"{_flag(param)}{metavar} is required"
        return "a required value is missing"
    if isinstance(exc, BadParameter):
        value, why = _value_problem(exc)
        flag = _flag(exc.param) if exc.param is not None else ""
        where = " ".join(x for x in (flag, value) if x)
        return f"{where}: {why}" if where else why
    if isinstance(exc, NoSuchOption):
        name = _one_line(exc.option_name)
        options = _long_options(ctx)
        if name.startswith("--"):
            hint = _suggest(name, options)
        else:  # -v: the long options that start with its letter
            starting = [o for o in options if o[2:3] == name[1:2]]
            hint = f"; did you mean {starting[0]}?" if len(starting) == 1 else ""
        return f"no option {name}{hint}"
    if isinstance(exc, BadOptionUsage):
        name = _one_line(exc.option_name)
        if "does not take a value" in exc.message:
            return f"{name} takes no value"
        if "requires" in exc.message:
            return f"{name} needs a value"
        return f"{name}: {_one_line(exc.message)}"
    return _one_line(exc.format_message())


def show_usage_error(exc: ClickException) -> None:
    """Print a usage error in the form of the module docstring."""
    ctx = getattr(exc, "ctx", None)
    path = command_path(ctx)
    text = f"{path}: error: {describe(exc)}\nTry '{path} --help' for more information.\n"
    stream = sys.stderr
    try:
        stream.write(text)
        stream.flush()
    except (OSError, ValueError):  # no standard error to speak to: the exit status still tells
        pass


# --- the application's classes ------------------------------------------------------------------


class _Argument(TyperArgument):
    """An argument shown as ``FILE...`` in the usage line and the help, without a Python type."""

    @property
    def display_name_raw(self) -> str:
        return _argument_name(self)

    def display_type_rich(self, ctx: Context) -> str | None:
        return None

    def _rich_display_name(self) -> str:
        return _argument_name(self)

    def _usage_display_name(self) -> str:
        name = _argument_name(self)
        return name if self.required else f"[{name}]"


def _tidy(params: list[Any]) -> list[Any]:
    """Help without Python types: arguments as :class:`_Argument`, flags with no metavariable,
    other options without one named after their option (``--plot-value PLOT_VALUE``); the
    completion options say so when the shell is not one they know."""
    for p in params:
        if isinstance(p, TyperArgument) and not isinstance(p, _Argument):
            p.__class__ = _Argument  # same fields; only what the help shows differs
        elif isinstance(p, TyperOption) and p.metavar is None:
            p.metavar = "" if (p.is_flag or p.count) else (p.name or "value").upper()
            if p.name in ("install_completion", "show_completion") and p.is_flag and p.callback is not None:
                p.callback = _knowing_the_shell(p.callback, _flag(p))
    return params


SHELLS = ("bash", "zsh", "fish", "powershell", "pwsh")
"""The shells whose completion typer writes."""


def _knowing_the_shell(callback: Any, flag: str) -> Any:
    """``callback`` of a completion option, after a check that the shell running ``manip`` is
    one of :data:`SHELLS` (typer's own message names no shell: ``Shell None is not supported``)."""

    def checked(ctx: Context, param: Parameter, value: Any) -> Any:
        if value and not ctx.resilient_parsing:
            from typer._completion_shared import _get_shell_name

            shell = _get_shell_name()
            if shell not in SHELLS:
                which = f"the shell {shell!r}" if shell else "an unknown shell"
                say(f"{PROG}: error: {flag}: manip runs in {which}; completion is written for {', '.join(SHELLS)}")
                raise Exit(1)
        return callback(ctx, param, value)

    return checked


def _reflowed(text: str | None) -> str | None:
    """Help text whose paragraphs are each one line, for the help to wrap them to the terminal
    (typer keeps the line breaks of all but the first)."""
    if not text:
        return text
    return "\n\n".join(" ".join(p.split()) for p in inspect.cleandoc(text).split("\n\n"))


class Command(TyperCommand):
    """A command of ``manip``: the help of :func:`_tidy`, extra arguments refused in the module's form."""

    def __init__(self, *args: Any, **kwargs: Any):
        super().__init__(*args, **kwargs)
        self.help = _reflowed(self.help)

    def get_params(self, ctx: Context) -> list[Any]:
        return _tidy(super().get_params(ctx))

    def parse_args(self, ctx: Context, args: list[str]) -> list[str]:
        allow = ctx.allow_extra_args
        ctx.allow_extra_args = True
        try:
            rest = super().parse_args(ctx, args)
        except UsageError as exc:  # the parser's own (an option without its value) have no context
            if exc.ctx is None:
                exc.ctx = ctx
            raise
        finally:
            ctx.allow_extra_args = allow
        if rest and not allow and not ctx.resilient_parsing:
            raise UsageError(f"unexpected argument {_one_line(rest[0])!r}" + _takes(self), ctx)
        return rest


def _takes(command: TyperCommand) -> str:
    args = [p for p in command.params if isinstance(p, TyperArgument)]
    if len(args) == 1 and args[0].nargs == 1:
        return f" (it takes one {_argument_name(args[0])})"
    return ""


class CommandGroup(TyperGroup):
    """``manip`` itself: its commands, usage errors in the module's form, ``manip`` as its name."""

    def get_params(self, ctx: Context) -> list[Any]:
        return _tidy(super().get_params(ctx))

    def resolve_command(self, ctx: Context, args: list[str]) -> Any:
        name = args[0]
        if self.get_command(ctx, name) is None and not ctx.resilient_parsing and not name.startswith("-"):
            commands = list(self.list_commands(ctx))
            hint = _suggest(name, commands)
            raise UsageError(f"no command {_one_line(name)!r}{hint} (commands: {', '.join(commands)})", ctx)
        return super().resolve_command(ctx, args)

    def main(  # type: ignore[override]
        self,
        args: Sequence[str] | None = None,
        prog_name: str | None = None,
        complete_var: str | None = None,
        standalone_mode: bool = True,
        **extra: Any,
    ) -> Any:
        if not standalone_mode:
            return super().main(args, PROG, complete_var, standalone_mode=False, **extra)
        try:
            code = super().main(args, PROG, complete_var, standalone_mode=False, **extra)
        except NoArgsIsHelpError:  # the help is printed already
            sys.exit(2)
        except ClickException as exc:
            if isinstance(exc, UsageError):
                show_usage_error(exc)
            else:
                say(f"{PROG}: error: {_one_line(exc.format_message())}")
            sys.exit(exc.exit_code)
        except Abort:
            say(f"{PROG}: aborted")
            sys.exit(1)
        except Exit as exc:  # pragma: no cover - typer returns its code instead
            sys.exit(exc.exit_code)
        sys.exit(code if isinstance(code, int) else 0)


def say(text: str) -> None:
    """One line on standard error, if it can still be written (a terminal hung up cannot)."""
    try:
        sys.stderr.write(text + "\n")
        sys.stderr.flush()
    except (OSError, ValueError):
        pass


def fail_usage(flag: str, value: str | None, message: str) -> NoReturn:
    """Stop the command with a usage error of ``flag`` (see :class:`OptionError`)."""
    raise OptionError(flag, value, message)
