"""The ``manip`` command line: a thin layer that turns library results and errors into output.

This is the full parser (typer). ``manip`` starts in :mod:`manipcli.launch`, which runs the
plain calls of ``analyze`` and ``validate`` without it; both call :mod:`manipcli.commands`.
"""

from __future__ import annotations

import os
import sys
import tempfile
from enum import StrEnum
from pathlib import Path
from typing import Annotated

import typer

from . import __version__, commands
from .commands import report, shown, write_output
from .errors import AnalysisError, InputError, ManipError

app = typer.Typer(
    add_completion=False,
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    help="Mobility and manipulability of cooperating robots and closed chains with passive joints.",
)


class Format(StrEnum):
    table = "table"
    json = "json"
    jsonl = "jsonl"


def _version(value: bool) -> None:
    if value:
        typer.echo(f"manip {__version__}")
        raise typer.Exit(0)


@app.callback()
def _root(
    version: Annotated[
        bool, typer.Option("--version", callback=_version, is_eager=True, help="Print the version.")
    ] = False,
) -> None:
    """Mobility and manipulability of cooperating robots and closed chains with passive joints."""


def _run(command, *args) -> None:
    """Run one of :mod:`manipcli.commands`, turning its exit into typer's."""
    try:
        command(*args)
    except commands.Exit as exc:
        raise typer.Exit(exc.code) from None


def analyze_all(files: list[str], tol: float) -> list:
    """:func:`manipcli.commands.analyze_all` for the commands defined with typer."""
    try:
        return commands.analyze_all(files, tol)
    except commands.Exit as exc:
        raise typer.Exit(exc.code) from None


@app.command()
def analyze(
    files: Annotated[list[str], typer.Argument(metavar="FILE...", help="Mechanism files; - reads standard input.")],
    format: Annotated[Format, typer.Option("--format", "-f", help="Output format.")] = Format.table,
    tol: Annotated[
        float,
        typer.Option(help="Relative tolerance of the rank decisions (× max(1, σ_max) of the constraint)."),
    ] = 1e-9,
    directions: Annotated[
        bool, typer.Option("--directions", help="Include principal directions in task and joint space.")
    ] = False,
    output: Annotated[
        Path | None, typer.Option("--output", "-o", help="Write the result to this file (atomically).")
    ] = None,
) -> None:
    """Mobility dimensions and manipulability eigenvalues of each mechanism file."""
    if not tol > 0 or tol >= 1:
        raise typer.BadParameter("must be a number between 0 and 1", param_hint="--tol")
    _run(commands.analyze, files, format.value, tol, directions, output)


@app.command()
def validate(
    files: Annotated[list[str], typer.Argument(metavar="FILE...", help="Mechanism files; - reads standard input.")],
) -> None:
    """Check mechanism files; print nothing but the problems; exit 0 when all are valid."""
    _run(commands.validate, files)


class MatrixFormat(StrEnum):
    table = "table"
    json = "json"


@app.command()
def matrices(
    file: Annotated[str, typer.Argument(metavar="FILE", help="Mechanism file; - reads standard input.")],
    format: Annotated[MatrixFormat, typer.Option("--format", "-f", help="Output format.")] = MatrixFormat.table,
    output: Annotated[
        Path | None, typer.Option("--output", "-o", help="Write to this file (atomically).")
    ] = None,
) -> None:
    """The assembled J~, G~, H, J_a, J_p and G, with row and column labels."""
    from .api import load
    from .api import matrices as assemble
    from .result import dumps, matrices_dict

    try:
        loaded = load(file)
        asm = assemble(loaded)
    except ManipError as exc:
        report(exc, shown(file))
        raise typer.Exit(1) from None
    data = matrices_dict(asm, loaded.mechanism.name, loaded.file)
    if format is MatrixFormat.json:
        write_output(dumps(data) + "\n", output)
        return
    from .render import render_matrices

    write_output(render_matrices(data), output)


@app.command()
def schema(
    output: Annotated[
        Path | None, typer.Option("--output", "-o", help="Write to this file (atomically).")
    ] = None,
) -> None:
    """The JSON Schema of the mechanism file, for editors' YAML language servers."""
    from .result import dumps
    from .schema import json_schema

    write_output(dumps(json_schema()) + "\n", output)


@app.command()
def check(
    file: Annotated[str, typer.Argument(metavar="FILE", help="Mechanism file; - reads standard input.")],
    golden: Annotated[Path, typer.Option("--golden", "-g", help="Stored result (JSON of manip analyze).")],
    rtol: Annotated[float, typer.Option(help="Relative tolerance of numbers.")] = 1e-7,
    atol: Annotated[float, typer.Option(help="Absolute tolerance of numbers.")] = 1e-10,
    tol: Annotated[
        float | None, typer.Option(help="Rank tolerance (default: the one stored in the result).")
    ] = None,
) -> None:
    """Re-run the analysis and compare it with a stored result, key by key; exit 1 on a difference."""
    import json

    from .api import analyze as run
    from .golden import compare, is_result

    if rtol < 0 or atol < 0:
        raise typer.BadParameter("tolerances must not be negative", param_hint="--rtol/--atol")
    try:
        stored = json.loads(golden.read_text(encoding="utf-8"))
    except OSError as exc:
        typer.echo(f"{golden}: error: cannot read the stored result: {exc.strerror or exc}", err=True)
        raise typer.Exit(1) from None
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        typer.echo(f"{golden}: error: not a JSON file ({exc})", err=True)
        raise typer.Exit(1) from None
    if not is_result(stored):
        typer.echo(f"{golden}: error: not a stored result of manip analyze (no 'format' tag)", err=True)
        raise typer.Exit(1)
    stored_tol = stored.get("rank", {}).get("tol") if isinstance(stored.get("rank"), dict) else None
    use_tol = tol if tol is not None else stored_tol if isinstance(stored_tol, float) else 1e-9
    try:
        result = run(file, tol=use_tol)
    except ManipError as exc:
        report(exc, shown(file))
        raise typer.Exit(1) from None
    with_directions = any(isinstance(v, dict) and "directions" in v for v in stored.values())
    diffs = compare(stored, result.to_dict(with_directions), rtol=rtol, atol=atol)
    if diffs:
        for d in diffs:
            typer.echo(d.format())
        typer.echo(f"{result.file}: {len(diffs)} difference(s) from {golden}", err=True)
        raise typer.Exit(1)
    typer.echo(f"{result.file}: matches {golden} (rtol {rtol:g}, atol {atol:g})")


from .plotcli import register as _register_plot  # noqa: E402

_register_plot(app)


class SweepFormat(StrEnum):
    csv = "csv"
    json = "json"
    jsonl = "jsonl"


class _Sink:
    """Standard output, or a temporary file renamed onto ``output`` only when all went well."""

    def __init__(self, output: Path | None):
        self.output = output
        self.tmp: str | None = None

    def __enter__(self):
        if self.output is None:
            return sys.stdout
        target = self.output.resolve()
        try:
            fd, self.tmp = tempfile.mkstemp(prefix=f".{target.name}.", dir=target.parent)
        except OSError as exc:
            commands.cannot_write(self.output, exc)
        self.fh = os.fdopen(fd, "w", encoding="utf-8", newline="")
        return self.fh

    def __exit__(self, kind, value, tb):
        if self.output is None:
            sys.stdout.flush()
            return False
        self.fh.close()
        if kind is None:
            try:
                os.chmod(self.tmp, commands.umask_mode())
                os.replace(self.tmp, self.output.resolve())
            except OSError as exc:
                os.unlink(self.tmp)
                commands.cannot_write(self.output, exc)
        elif self.tmp and os.path.exists(self.tmp):
            os.unlink(self.tmp)
        return False


@app.command()
def sweep(
    file: Annotated[str, typer.Argument(metavar="FILE", help="Mechanism file; - reads standard input.")],
    vary: Annotated[
        list[str],
        typer.Option("--vary", "-v", metavar="JOINT=START:STOP:N", help="A joint to vary (file's angle unit); repeat for a grid."),
    ],
    format: Annotated[SweepFormat, typer.Option("--format", "-f", help="Output format.")] = SweepFormat.csv,
    tol: Annotated[float, typer.Option(help="Relative tolerance of the rank decisions.")] = 1e-9,
    jobs: Annotated[int, typer.Option("--jobs", "-j", min=1, help="Processes for the analysis.")] = 1,
    output: Annotated[
        Path | None, typer.Option("--output", "-o", help="Write to this file (atomically).")
    ] = None,
    plot: Annotated[
        Path | None, typer.Option("--plot", help="Also draw a map of the sweep (.png, .svg, .pdf).")
    ] = None,
    plot_value: Annotated[
        str, typer.Option("--plot-value", help="Column to map with --plot.")
    ] = "kinematic.isotropy",
) -> None:
    """Analyse a grid of configurations: closes the chains at every point, then analyses it."""
    import csv

    from .api import load
    from .sweep import Sweep, Vary

    if not 0 < tol < 1:
        raise typer.BadParameter("must be a number between 0 and 1", param_hint="--tol")
    try:
        specs = [Vary.parse(v) for v in vary]
    except ValueError as exc:
        raise typer.BadParameter(str(exc), param_hint="--vary") from None
    if plot is not None and format is not SweepFormat.csv:
        raise typer.BadParameter("--plot draws from the CSV rows: use --format csv (the default)", param_hint="--plot")
    shown = "<stdin>" if file == "-" else file
    try:
        sw = Sweep(load(file), specs, tol=tol)
    except ManipError as exc:
        report(exc, shown)
        raise typer.Exit(1) from None
    executor = None
    if jobs > 1:
        from concurrent.futures import ProcessPoolExecutor

        executor = ProcessPoolExecutor(max_workers=jobs)
    progress_ctx, advance = _progress(sw.size)
    kind = "csv" if format is SweepFormat.csv else "json"
    import contextlib

    try:
        with contextlib.ExitStack() as stack:
            # the rows are kept in a temporary file only when a map is drawn from them
            tee = stack.enter_context(tempfile.TemporaryFile("w+", encoding="utf-8")) if plot else None
            with progress_ctx, _Sink(output) as out:
                lines = sw.lines(kind, progress=advance, executor=executor)
                _write_sweep(format, sw, lines, out, tee)
            if plot is not None and tee is not None:
                from .plot import plot_sweep, save_figure

                tee.seek(0)
                rows = list(csv.DictReader(tee))
                save_figure(plot_sweep(rows, value=plot_value, title=f"{sw.mech.name}: {plot_value}"), plot)
    except ManipError as exc:
        report(exc, shown)
        raise typer.Exit(1) from None
    finally:
        if executor is not None:
            executor.shutdown()


def _write_sweep(format: SweepFormat, sw, lines, out, tee) -> None:
    """Write the rows of a sweep in its format (CSV rows also to ``tee`` when given)."""
    import csv

    from .result import dumps
    from .sweep import columns, header_dict, row_format

    if format is SweepFormat.csv:
        for sink in (out, tee) if tee else (out,):
            csv.writer(sink, lineterminator="\n").writerow(columns(row_format(sw)))
        for line in lines:
            out.write(line + "\n")
            if tee:
                tee.write(line + "\n")
    elif format is SweepFormat.jsonl:
        for line in lines:
            out.write(line + "\n")
    else:
        head = dumps(header_dict(sw), indent=None)
        out.write(head[:-1] + ', "points": [\n')
        for k, line in enumerate(lines):
            out.write(("" if k == 0 else ",\n") + line)
        out.write("\n]}\n")


def _progress(total: int):
    """A rich progress bar on standard error for long runs, when it is a terminal."""
    import contextlib

    if total < 2000 or not sys.stderr.isatty():
        return contextlib.nullcontext(), None
    from rich.console import Console
    from rich.progress import Progress

    bar = Progress(console=Console(stderr=True), transient=True)
    task = bar.add_task("closing", total=total)
    return bar, lambda k: bar.advance(task, k)


def main(args: list[str] | None = None) -> None:
    """Entry point of the full parser (``manip`` itself starts in :mod:`manipcli.launch`): no
    traceback reaches the user unless ``MANIP_DEBUG`` is set."""
    try:
        app(args=args)
    except commands.Exit as exc:  # from a helper of manipcli.commands, outside _run
        sys.exit(exc.code)
    except (AnalysisError, InputError) as exc:  # pragma: no cover - commands report their own
        report(exc, "manip")
        sys.exit(1)
    except KeyboardInterrupt:
        sys.exit(130)
    except Exception as exc:
        commands.internal_error(exc)
