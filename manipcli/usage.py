"""The help of the command line, the same layout for every command.

The help lists each option with a metavariable (``--tol T``) and flags with none, instead of
the Python types typer shows (``<float>``, ``<bool>``, ``<list[str]>``), and the usage line
reads ``manip analyze [OPTIONS] FILE...``, whatever name the program was started by.

:class:`Group` and :class:`Command` are the typer classes of the application; they rely on the
vendored click of typer (``typer._click``), which typer does not re-export.
"""

from __future__ import annotations

import inspect
import sys
from collections.abc import Sequence
from typing import Any

from typer._click.core import Context, Parameter
from typer.core import TyperArgument, TyperCommand, TyperGroup, TyperOption
from typer.exceptions import Exit

PROG = "manip"
"""The program's name in usage lines, messages and shell completion, however it was started
(``manip``, ``python -m manipcli``)."""

HELP_OPTIONS = ["-h", "--help"]


def _flag(param: Parameter) -> str:
    """How an option is named in a message: its long option, else its first."""
    longs = [o for o in param.opts if o.startswith("--")]
    return (longs or list(param.opts) or [param.name or ""])[0]


def _argument_name(param: TyperArgument) -> str:
    name = param.metavar or (param.name or "").upper()
    return f"{name}..." if param.nargs != 1 else name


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
                _say(f"{PROG}: error: {flag}: manip runs in {which}; completion is written for {', '.join(SHELLS)}")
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
    """A command of ``manip``: the help of :func:`_tidy`, its paragraphs reflowed."""

    def __init__(self, *args: Any, **kwargs: Any):
        super().__init__(*args, **kwargs)
        self.help = _reflowed(self.help)

    def get_params(self, ctx: Context) -> list[Any]:
        return _tidy(super().get_params(ctx))


class Group(TyperGroup):
    """``manip`` itself: its commands, and ``manip`` as its name."""

    def get_params(self, ctx: Context) -> list[Any]:
        return _tidy(super().get_params(ctx))

    def main(  # type: ignore[override]
        self,
        args: Sequence[str] | None = None,
        prog_name: str | None = None,
        complete_var: str | None = None,
        standalone_mode: bool = True,
        **extra: Any,
    ) -> Any:
        return super().main(args, PROG, complete_var, standalone_mode, **extra)


def _say(text: str) -> None:
    try:
        sys.stderr.write(text + "\n")
        sys.stderr.flush()
    except (OSError, ValueError):
        pass
