"""The ``manip`` command line: it declares the commands and turns results and errors into output.

The work of every command is done by library functions that return data or raise
(:mod:`manipcli.api`, :mod:`manipcli.golden`, :mod:`manipcli.sweep`, :mod:`manipcli.picture`,
:mod:`manipcli.sweepmap`); each module is imported when the command that needs it runs.

This module does not use ``from __future__ import annotations``: typer reads the commands'
annotations at every call, and evaluating them from strings costs more than the analysis of a
small mechanism.
"""

import os
import sys
from collections.abc import Callable, Iterable
from contextlib import AbstractContextManager
from enum import StrEnum
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any, NoReturn

import typer

from . import __version__
from .defaults import DEFAULT_ATOL, DEFAULT_RTOL, DEFAULT_TOL, INDEX_NAMES, MIN_TOL
from .errors import FileError, InputError, ManipError
from .usage import HELP_OPTIONS, PROG, Command, CommandGroup, fail_usage, say

if TYPE_CHECKING:  # pragma: no cover
    from .errors import Problem
    from .result import Result

app = typer.Typer(
    cls=CommandGroup,
    context_settings={"help_option_names": HELP_OPTIONS},
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    help="Mobility and manipulability of cooperating robots and closed chains with passive joints.",
)


# --- turning results and errors into output ---------------------------------------------------


def _echo(text: str, err: bool = False) -> None:
    stream = sys.stderr if err else sys.stdout
    stream.write(text + "\n")
    stream.flush()


def _shown(file: str) -> str:
    """How a file argument is named in messages (``-`` is standard input)."""
    return "<stdin>" if file == "-" else file


def report(exc: ManipError, file: str) -> None:
    """Print an error to standard error: ``file:line:col: key: message`` for each problem of an
    input file, ``file: error: message`` otherwise."""
    if isinstance(exc, InputError):
        for problem in exc.problems:
            _echo(problem.format(), err=True)
    elif isinstance(exc, FileError):
        _echo(f"{exc.target}: error: {exc.message}", err=True)
    else:
        _echo(f"{file}: error: {exc}", err=True)


def _fail(exc: ManipError, file: str) -> NoReturn:
    report(exc, file)
    raise typer.Exit(1)


def _check_tol(tol: float) -> None:
    if not MIN_TOL <= tol < 1:
        fail_usage("--tol", f"{tol:g}", f"must be a number from {MIN_TOL:.3g} (the machine precision) to below 1")


def _write(text: str, output: Path | None) -> None:
    """Write a command's output whole (standard output when ``output`` is None)."""
    from .output import write_output

    try:
        write_output(text, output)
    except ManipError as exc:
        _fail(exc, str(output))


def _path_of(flag: str) -> Callable[[str], Path]:
    """The parser of an option naming a file to write: a path; an empty name is a usage error
    (``Path('')`` would be ``.``, the working directory)."""

    def parse(value: str) -> Path:
        if value == "":
            fail_usage(flag, "''", "the name is empty")
        return Path(value)

    return parse


output_path = _path_of("--output")


def _read_for_limbs() -> list[str]:
    """The URDF and xacro files read so far for ``urdf:`` limbs (inputs too, though not named on
    the command line); none when no such limb was read (the module is not even imported)."""
    urdf = sys.modules.get("manipcli.urdf")
    return [] if urdf is None else urdf.files_read()


def _not_an_input(output: "Path | str | None", inputs: "list[str]", flag: str = "--output") -> None:
    """A usage error when ``output`` is one of ``inputs`` (the same file, also through a link):
    writing it would replace an input with the command's output."""
    from .output import same_file

    if output is None or str(output) == "-":
        return
    for file in inputs:
        if file != "-" and same_file(output, file):
            shown = f"the input {file}" if str(output) == file else f"the input {file} (the same file)"
            fail_usage(flag, str(output), f"is {shown}; write the output to another file")


def analyze_each(
    files: list[str], tol: float, *, polytopes: bool = False, closure: "dict[str, Any] | None" = None, task: str = "all"
) -> "tuple[list[Result], bool]":
    """Analyse every file, reporting each one's problems and warnings on standard error: the
    results of the valid files, and whether any failed. With ``polytopes``, each result's
    capacity polytopes are computed here too (the output needs them), inside the progress.

    On a terminal, work that lasts more than a second shows a bar of the files on standard
    error (:func:`manipcli.progress.file_bar`), the file being analysed beside it; with
    ``polytopes`` the polytopes' own bar (:func:`_compute_polytopes`) shows instead, since a
    terminal shows one live display at a time."""
    import contextlib

    from .api import analyze as run
    from .friction import OptionError

    results = []
    failed = False
    shown, done = (contextlib.nullcontext(), lambda name: None) if polytopes else _file_progress(files)
    with shown:
        for k, file in enumerate(files):
            try:
                try:
                    result = run(file, tol=tol, polytopes=polytopes, task=task, **_closure_kwargs(closure))
                except OptionError as exc:  # --load of the wrong size for this file
                    fail_usage(f"--{exc.option.replace('_', '-')}", _shown(file), str(exc))
                if polytopes:
                    _compute_polytopes(result)
            except ManipError as exc:
                report(exc, _shown(file))
                failed = True
                continue
            finally:
                done(_shown(files[k + 1]) if k + 1 < len(files) else "")
            _file_warnings(result.file_warnings)
            for message in result.warnings:
                _echo(f"{result.file}: warning: {message}", err=True)
            results.append(result)
    return results, failed


def _closure_kwargs(closure: "dict[str, Any] | None") -> dict[str, Any]:
    """The friction analysis's options of ``manip analyze`` (``--cone-edges``, ``--torque-scale``,
    ``--load``) as keywords of :func:`manipcli.analyze`."""
    if not closure:
        return {}
    out = {k: v for k, v in closure.items() if k != "load" and v is not None}
    if closure.get("load") is not None:
        out["load_wrench"] = closure["load"]
    return out


def _load_option(text: str | None) -> "list[float] | None":
    """``--load fx,fy,mz`` (or six numbers) as numbers; a usage error otherwise."""
    if text is None:
        return None
    import math

    try:
        values = [float(v) for v in text.replace(" ", "").split(",")]
    except ValueError:
        fail_usage("--load", text, "must be the wrench's numbers separated by commas (fx,fy,mz planar, fx,fy,fz,mx,my,mz spatial)")
    if not all(math.isfinite(v) for v in values):
        fail_usage("--load", text, "must be finite numbers")
    return values


def _file_progress(files: list[str]) -> tuple[AbstractContextManager[Any], Callable[[str], None]]:
    """The bar of :func:`analyze_each` where standard error is a terminal; else nothing."""
    import contextlib

    if not sys.stderr.isatty():
        return contextlib.nullcontext(), lambda name: None
    from .progress import file_bar

    return file_bar(len(files), first=_shown(files[0]) if files else "")


def _load_one(file: str, output: "Path | str | None") -> Any:
    """The mechanism ``file`` loaded for a command that writes ``output``: a usage error when
    ``output`` is the file or a URDF it reads, the file's errors reported (exit 1), its warnings
    said."""
    from .api import load

    _not_an_input(output, [file])
    try:
        loaded = load(file)
    except ManipError as exc:
        _fail(exc, _shown(file))
    _not_an_input(output, _read_for_limbs())
    _file_warnings(loaded.warnings)
    return loaded


def _file_warnings(warnings: "tuple[Problem, ...]") -> None:
    """A file's own warnings on standard error, each at its place: ``FILE:LINE:COL: key: warning: ...``."""
    from .loader import format_warning

    for w in warnings:
        _echo(format_warning(w), err=True)


def _compute_polytopes(result: "Result") -> None:
    """Compute the polytopes of ``result`` (:meth:`~manipcli.result.Result.computed_polytopes`)
    in a thread of their own while this one waits, a tenth of a second at a time, so that
    Ctrl-C and the stop signals act at once even while the geometry runs in C (qhull lets
    go of the interpreter); the thread is a daemon, and ends with the process. On a terminal,
    work that reports its progress and lasts over half a second shows a bar on standard error."""
    import threading

    failure: list[BaseException] = []
    tell, bar = _polytope_progress()

    def work() -> None:
        try:
            result.computed_polytopes(progress=tell)
        except BaseException as exc:  # noqa: BLE001 - handed to the waiting thread
            failure.append(exc)

    worker = threading.Thread(target=work, name="polytopes", daemon=True)
    with bar:
        worker.start()
        while worker.is_alive():
            worker.join(0.1)
    if failure:
        raise failure[0]


def _polytope_progress() -> "tuple[Callable[[str, int, int], None] | None, AbstractContextManager[Any]]":
    """The progress callback ``(name, done, total)`` of polytope work and the context that shows
    it: a rich bar on standard error when it is a terminal, drawn once the work has lasted half
    a second; nothing (``None``) otherwise."""
    import contextlib

    if not sys.stderr.isatty():
        return None, contextlib.nullcontext()
    import time

    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    bar = Progress(
        TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(),
        console=Console(stderr=True), transient=True,
    )
    tasks: dict[str, Any] = {}
    start = time.monotonic()
    shown: list[bool] = []

    def tell(name: str, done: int, total: int) -> None:
        if not shown:
            if time.monotonic() - start < 0.5:
                return
            bar.start()
            shown.append(True)
        if name not in tasks:
            tasks[name] = bar.add_task(name.replace("_", " "), total=max(total, 1))
        bar.update(tasks[name], completed=done, total=max(total, 1))

    @contextlib.contextmanager
    def showing() -> Any:
        try:
            yield
        finally:
            if shown:
                with contextlib.suppress(OSError, ValueError):
                    bar.stop()

    return tell, showing()


def analyze_all(files: list[str], tol: float, polytopes: bool = False) -> "list[Result]":
    """Analyse every file as :func:`analyze_each` does; exit 1 (after all files) if any failed,
    so that nothing is written for a partial batch."""
    results, failed = analyze_each(files, tol, polytopes=polytopes)
    if failed:
        raise typer.Exit(1)
    return results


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


# --- analyze, validate, matrices, schema, check ------------------------------------------------


class Task(StrEnum):
    all = "all"
    translation = "translation"
    rotation = "rotation"


class Format(StrEnum):
    table = "table"
    json = "json"
    jsonl = "jsonl"
    csv = "csv"


FILES = Annotated[list[str], typer.Argument(metavar="FILE", help="Mechanism files; - reads standard input.")]
FILE = Annotated[str, typer.Argument(metavar="FILE", help="Mechanism file; - reads standard input.")]
TOL = Annotated[
    float,
    typer.Option(metavar="T", help="Relative tolerance of the rank decisions (times max(1, sigma_max) of the constraint)."),
]
OUTPUT = Annotated[
    Path | None,
    typer.Option(
        "--output", "-o", metavar="OUT", parser=output_path, help="Write to this file (atomically); - is standard output."
    ),
]
POLYTOPES = Annotated[
    bool,
    typer.Option(
        "--polytopes",
        help="Also the velocity and force polytopes of the actuator limits (velocity_limit, torque_limit).",
    ),
]


@app.command(cls=Command)
def analyze(
    files: FILES,
    format: Annotated[
        Format,
        typer.Option(
            "--format",
            "-f",
            metavar="FORMAT",
            help="table; json: an object, a list for several files; jsonl: a line per file; csv: a row per file.",
        ),
    ] = Format.table,
    tol: TOL = DEFAULT_TOL,
    directions: Annotated[
        bool, typer.Option("--directions", help="Include principal directions in task and joint space.")
    ] = False,
    joint_directions: Annotated[
        bool,
        typer.Option(
            "--joint-directions",
            help="With the table: also the actuator rates and torques of each principal axis (implies --directions).",
        ),
    ] = False,
    polytopes: POLYTOPES = False,
    poses: Annotated[
        bool,
        typer.Option("--poses", help="Also each contact's point and frame, each limb's link frames and joint axes, in the world."),
    ] = False,
    output: OUTPUT = None,
    cone_edges: Annotated[
        int | None,
        typer.Option("--cone-edges", metavar="N", help="Edges of a spatial friction cone's pyramid (3 to 64; default 8; planar: 2)."),
    ] = None,
    torque_scale: Annotated[
        float | None,
        typer.Option("--torque-scale", metavar="L", help="The length that divides moments in epsilon (default: farthest contact from p)."),
    ] = None,
    load: Annotated[
        str | None,
        typer.Option("--load", metavar="W", help="An external wrench on the object at p, fx,fy,mz or fx,..,mz: can the contacts bear it?"),
    ] = None,
    task: Annotated[
        Task,
        typer.Option("--task", metavar="TASK", help="all; translation or rotation: each index projected onto those task coordinates."),
    ] = Task.all,
) -> None:
    """Mobility dimensions and manipulability eigenvalues of each mechanism file.

    Every valid file is analysed and printed; the problems of the others go to standard error,
    and the exit status is then 1. With -o, a bad file means nothing is written.
    """
    _check_tol(tol)
    task_name = task.value  # the indices and the polytopes projected onto those coordinates
    _not_an_input(output, files)
    to_file = output is not None and str(output) != "-"
    from .friction import MAX_CONE_EDGES, MIN_CONE_EDGES

    if cone_edges is not None and not MIN_CONE_EDGES <= cone_edges <= MAX_CONE_EDGES:
        fail_usage("--cone-edges", str(cone_edges), f"must be a whole number from {MIN_CONE_EDGES} to {MAX_CONE_EDGES}")
    if torque_scale is not None and not (torque_scale > 0 and torque_scale < float("inf")):
        fail_usage("--torque-scale", f"{torque_scale:g}", "must be a positive length")
    closure = {"cone_edges": cone_edges, "torque_scale": torque_scale, "load": _load_option(load)}
    results, failed = analyze_each(files, tol, polytopes=polytopes, closure=closure, task=task_name)
    results = [r.with_poses(poses) for r in results]
    _not_an_input(output, _read_for_limbs())
    if failed and to_file:  # -o writes the whole batch or nothing
        raise typer.Exit(1)
    if results:
        text = _analysis_text(
            results, format, directions or joint_directions, joint_directions, several=len(files) > 1, to_file=to_file
        )
        _write(text, output)
    if failed:
        raise typer.Exit(1)


def _analysis_text(
    results: "list[Result]", format: Format, directions: bool, joint: bool, *, several: bool, to_file: bool
) -> str:
    """The output of ``manip analyze``; a JSON list when ``several`` files were named (whatever
    number of them is valid), else one object. ``joint``: the table's principal axes also in
    actuator space."""
    from .result import for_stream
    from .terminal import output_encoding

    encoding = output_encoding(to_file=to_file)
    if format is Format.table:
        from .render import render_tables
        from .terminal import output_width

        width = output_width(to_file=to_file)
        return "".join(render_tables(r, width, directions=directions, joint=joint, encoding=encoding) for r in results)
    if format is Format.csv:
        from .files_csv import csv_text

        return for_stream(csv_text(results), encoding, json=False)
    from .result import dumps

    if format is Format.jsonl:
        return "".join(dumps(r.to_dict(directions), indent=None, encoding=encoding) + "\n" for r in results)
    if not several:
        return dumps(results[0].to_dict(directions), encoding=encoding) + "\n"
    return dumps([r.to_dict(directions) for r in results], encoding=encoding) + "\n"


@app.command(cls=Command)
def validate(files: FILES) -> None:
    """Check mechanism files; print nothing but the problems; exit 0 when all are valid."""
    from .api import load

    failed = False
    for file in files:
        try:
            _file_warnings(load(file).warnings)
        except ManipError as exc:
            report(exc, _shown(file))
            failed = True
    if failed:
        raise typer.Exit(1)


class MatrixFormat(StrEnum):
    table = "table"
    json = "json"


class AngleUnit(StrEnum):
    rad = "rad"
    deg = "deg"


@app.command(cls=Command)
def matrices(
    file: FILE,
    format: Annotated[
        MatrixFormat, typer.Option("--format", "-f", metavar="FORMAT", help="table or json.")
    ] = MatrixFormat.table,
    output: OUTPUT = None,
) -> None:
    """The assembled J~, G~, H, J_a, J_p and G, with row and column labels."""
    from .api import matrices as assemble
    from .result import dumps, matrices_dict

    loaded = _load_one(file, output)
    try:
        asm = assemble(loaded)
    except ManipError as exc:
        _fail(exc, _shown(file))
    data = matrices_dict(asm, loaded.mechanism.name, loaded.file, loaded.mechanism.length_unit)
    from .terminal import output_encoding

    to_file = output is not None and str(output) != "-"
    if format is MatrixFormat.json:
        _write(dumps(data, encoding=output_encoding(to_file)) + "\n", output)
        return
    from .render import render_matrices
    from .result import round_off
    from .terminal import output_width

    text = render_matrices(data, output_width(to_file), zero=round_off(asm), encoding=output_encoding(to_file))
    _write(text, output)


@app.command(cls=Command)
def fk(
    file: FILE,
    format: Annotated[
        MatrixFormat, typer.Option("--format", "-f", metavar="FORMAT", help="table or json.")
    ] = MatrixFormat.table,
    output: OUTPUT = None,
) -> None:
    """Forward kinematics: where each contact is, with its frame, and each limb's joint axes, in the world.

    The table ends with the contacts' centroid, written as the file's `object: {position: ...}`.
    """
    from .result import dumps, unit_key
    from .terminal import output_encoding

    loaded = _load_one(file, output)
    poses, mech = loaded.poses, loaded.mechanism
    to_file = output is not None and str(output) != "-"
    if format is MatrixFormat.json:
        from .poses import FORMAT
        from .result import sanitize

        data = {"format": FORMAT, "name": mech.name, "file": loaded.file, "planar": mech.planar, **unit_key(mech.length_unit)}
        data.update(poses.to_dict())
        data["centroid"] = [float(x) for x in poses.centroid]
        _write(dumps(sanitize(data), encoding=output_encoding(to_file)) + "\n", output)
        return
    from .render import Glyphs, pose_lines
    from .terminal import output_width

    encoding = output_encoding(to_file)
    lines = pose_lines(poses, mech.name, mech.length_unit, output_width(to_file), Glyphs.of(encoding))
    _write("".join(line + "\n" for line in lines), output)


@app.command("import-urdf", cls=Command)
def import_urdf(
    file: Annotated[str, typer.Argument(metavar="URDF", help="A URDF file (or a .xacro file, with xacro installed).")],
    base_link: Annotated[str, typer.Option("--base-link", metavar="LINK", help="The link at the limb's base.")],
    tip_link: Annotated[str, typer.Option("--tip-link", metavar="LINK", help="The last link of the limb.")],
    through: Annotated[
        str | None,
        typer.Option(
            "--through", metavar="LINK",
            help="The link both hang from, for a chain up from the base link to it and down to the tip link.",
            show_default=False,
        ),
    ] = None,
    name: Annotated[
        str | None, typer.Option("--name", metavar="NAME", help="The limb's name. (default: the URDF file's name)", show_default=False)
    ] = None,
    prefix: Annotated[str, typer.Option("--prefix", metavar="TEXT", help="Put in front of every joint's name.")] = "",
    angle_unit: Annotated[AngleUnit, typer.Option("--angle-unit", metavar="UNIT", help="rad or deg: the unit of the mechanism file.")] = AngleUnit.rad,
    package_path: Annotated[
        list[str] | None,
        typer.Option(
            "--package-path", metavar="DIR",
            help="A directory of ROS packages for $(find PKG), package:// and a xacro file's includes (repeatable; "
            "besides ROS_PACKAGE_PATH and AMENT_PREFIX_PATH).",
        ),
    ] = None,
    xacro_arg: Annotated[
        list[str] | None, typer.Option("--xacro-arg", metavar="NAME=VALUE", help="The value of a xacro file's $(arg NAME) (repeatable).")
    ] = None,
    xacro_env: Annotated[
        list[str] | None,
        typer.Option("--xacro-env", metavar="NAME", help="An environment variable a xacro file may read with $(env) or $(optenv) (repeatable)."),
    ] = None,
    output: OUTPUT = None,
) -> None:
    """Print a chain of a URDF file as a limb of `convention: urdf`, to paste under `limbs:`."""
    import math

    from .urdf import XacroOptions, limb_yaml, read_chain, urdf_target

    scale = math.pi / 180.0 if angle_unit is AngleUnit.deg else 1.0
    _not_an_input(output, [file])
    args = {}
    for text in xacro_arg or []:
        key, eq, value = text.partition("=")
        if not eq or not key.strip():
            fail_usage("--xacro-arg", text, "is not NAME=VALUE")
        args[key.strip()] = value
    for variable in xacro_env or []:
        if not variable or "=" in variable:
            fail_usage("--xacro-env", variable, "is not the name of an environment variable")
    options = XacroOptions(package_path=tuple(Path(p) for p in package_path or []), args=args, env=tuple(xacro_env or []))
    try:
        target = urdf_target(file, "", options)
        chain = read_chain(target, base_link, tip_link, prefix=prefix, angle_scale=scale, xacro=options, through=through)
    except ManipError as exc:
        _echo(f"{exc}", err=True)
        raise typer.Exit(1) from None
    limb = name if name is not None else Path(file).name.split(".")[0] or "limb"
    _write(limb_yaml(chain, limb_name=limb, angle_unit=angle_unit.value), output)


@app.command(cls=Command)
def schema(output: OUTPUT = None) -> None:
    """The JSON Schema of the mechanism file, for editors' YAML language servers."""
    from .result import dumps
    from .schema import json_schema

    _write(dumps(json_schema()) + "\n", output)


@app.command(cls=Command)
def check(
    file: FILE,
    golden: Annotated[
        Path, typer.Option("--golden", "-g", metavar="GOLDEN.json", help="Stored result (JSON of manip analyze).")
    ],
    rtol: Annotated[float, typer.Option(metavar="R", help="Relative tolerance of numbers.")] = DEFAULT_RTOL,
    atol: Annotated[float, typer.Option(metavar="A", help="Absolute tolerance of numbers.")] = DEFAULT_ATOL,
    tol: Annotated[
        float | None,
        typer.Option(metavar="T", help="Rank tolerance of the re-run (default: the one stored in the result)."),
    ] = None,
) -> None:
    """Re-run the analysis and compare it with a stored result, key by key; exit 1 on a difference."""
    from .golden import check as run

    for flag, value in (("--rtol", rtol), ("--atol", atol)):
        if not value >= 0:  # also refuses nan
            fail_usage(flag, f"{value:g}", "must be a non-negative number")
    if tol is not None:
        _check_tol(tol)
    try:
        outcome = run(file, golden, rtol=rtol, atol=atol, tol=tol)
    except ManipError as exc:
        _fail(exc, _shown(file))
    if outcome.differences:
        for d in outcome.differences:
            typer.echo(d.format())
        typer.echo(f"{outcome.file}: {len(outcome.differences)} difference(s) from {golden}", err=True)
        raise typer.Exit(1)
    with_tol = f", rank tol {tol:g}" if tol is not None else ""
    typer.echo(f"{outcome.file}: matches {golden} (rtol {rtol:g}, atol {atol:g}{with_tol})")


# --- sweep -------------------------------------------------------------------------------------


class SweepFormat(StrEnum):
    csv = "csv"
    json = "json"
    jsonl = "jsonl"
    parquet = "parquet"


@app.command(cls=Command)
def sweep(
    file: FILE,
    vary: Annotated[
        list[str] | None,
        typer.Option(
            "--vary", metavar="JOINT=START:STOP:N",
            help="A joint to vary (file's angle unit), or the object's pose (object.x|y|z|rx|ry|rz: the joints are solved); repeat for a grid."
        ),
    ] = None,
    format: Annotated[
        SweepFormat,
        typer.Option("--format", "-f", metavar="FORMAT", help="csv, json, jsonl or parquet (needs pyarrow: the extra parquet)."),
    ] = SweepFormat.csv,
    solve: Annotated[
        list[str] | None,
        typer.Option(
            "--solve",
            metavar="JOINT[,JOINT...]",
            help="Actuated joints the closure solves as well (the others not varied are held at the file's values); object.* components in a task-space sweep.",
        ),
    ] = None,
    tol: Annotated[float, typer.Option(metavar="T", help="Relative tolerance of the rank decisions.")] = DEFAULT_TOL,
    jobs: Annotated[
        int,
        typer.Option(
            "--jobs",
            "-j",
            metavar="N",
            help="Processes for the analysis, 1 to 256 (no more start than the CPUs it may use and the chunks of the grid).",
        ),
    ] = 1,
    output: OUTPUT = None,
    plot: Annotated[
        Path | None,
        typer.Option("--plot", metavar="IMAGE", parser=_path_of("--plot"), help="Also draw a map of the sweep (.png, .svg, .pdf)."),
    ] = None,
    plot_value: Annotated[
        str, typer.Option("--plot-value", metavar="COLUMN", help="Column to map with --plot.")
    ] = "kinematic.isotropy",
    polytopes: Annotated[
        bool,
        typer.Option("--polytopes", help="Also measure the velocity and force polytopes of the actuator limits at every point."),
    ] = False,
    plot_log: Annotated[
        bool, typer.Option("--log", help="Logarithmic colour scale of the --plot map.")
    ] = False,
    task: Annotated[
        Task,
        typer.Option("--task", metavar="TASK", help="all; translation or rotation: each index and polytope column projected onto those task coordinates."),
    ] = Task.all,
    points: Annotated[
        str | None,
        typer.Option(
            "--points",
            metavar="FILE",
            help="Listed configurations instead of a grid: CSV with a header of joint or object.* names, or JSON lines (- for standard input).",
        ),
    ] = None,
    scheduler: Annotated[
        str | None,
        typer.Option(
            "--scheduler",
            metavar="ADDRESS",
            help="Analyse the chunks on this dask.distributed scheduler (the extra dask), in place of --jobs.",
        ),
    ] = None,
) -> None:
    """Analyse a grid of configurations: closes the chains at every point, then analyses it."""
    from .api import load
    from .output import same_file
    from .sweep import MAX_JOBS

    _check_tol(tol)
    task_name = task.value  # the indices and the polytope columns projected onto those coordinates
    if format is SweepFormat.parquet:
        _check_binary_output(output)
    if jobs < 1:
        fail_usage("--jobs", str(jobs), "must be at least 1")
    if jobs > MAX_JOBS:
        fail_usage("--jobs", str(jobs), f"at most {MAX_JOBS} (and no more workers start than the CPUs the sweep may use)")
    if scheduler is not None and jobs != 1:
        fail_usage("--scheduler", scheduler, "the cluster's workers do the work: give either --scheduler or --jobs, not both")
    if points is not None and vary:
        fail_usage("--points", points, "give either --points or --vary, not both")
    if points is None and not vary:
        from .usage import UsageError, get_current_context

        raise UsageError("--vary JOINT=START:STOP:N is required (or --points FILE)", get_current_context(silent=True))
    if points == "-" and file == "-":
        fail_usage("--points", points, "the mechanism file is read from standard input already")
    specs = _sweep_grid_of(vary or [])
    _not_an_input(output, [file] + ([points] if points not in (None, "-") else []))
    _not_an_input(plot, [file], "--plot")
    if plot is not None and output is not None and str(output) != "-" and (plot == output or same_file(plot, output)):
        fail_usage("--plot", str(plot), "is the file of --output too; write the map to another file")
    shown = _shown(file)
    try:
        loaded = load(file)
    except ManipError as exc:
        _fail(exc, shown)
    _not_an_input(output, _read_for_limbs())
    _not_an_input(plot, _read_for_limbs(), "--plot")
    _file_warnings(loaded.warnings)
    solved = [name.strip() for text in solve or [] for name in text.split(",") if name.strip()]
    listed = _points_of(points, loaded) if points is not None else None
    sw = _sweep_of(loaded, vary or [], specs, solved, tol, polytopes, shown, listed, task_name)
    _run_sweep(sw, format, jobs, output, plot, plot_value, plot_log, shown, scheduler)


def _points_of(points: str, loaded: Any) -> Any:
    """The rows of ``--points`` (a file, or ``-``: standard input), read whole before any row is
    closed; a problem is an error at its line and column (exit 1)."""
    from .sweep.points import MAX_POINTS_BYTES, read_points

    shown = _shown(points)
    try:
        if points == "-":
            data = sys.stdin.buffer.read(MAX_POINTS_BYTES + 1)
        else:
            with open(points, "rb") as fh:
                data = fh.read(MAX_POINTS_BYTES + 1)
    except OSError as exc:
        _echo(f"{shown}: error: cannot read the points file: {exc.strerror or exc}", err=True)
        raise typer.Exit(1) from None
    try:
        from .sweep.task import PREFIX, components

        objects = [PREFIX + c for c in components(loaded.mechanism.planar)]
        return read_points(data, shown, loaded.kinematics.structure.joint_names, objects)
    except ManipError as exc:
        _fail(exc, shown)


def _check_binary_output(output: Path | None) -> None:
    """``--format parquet``: pyarrow installed, and the output not a terminal (binary there is
    of no use and can upset it); a pipe, a file or a device other than a terminal is fine."""
    from .sweep.rows import require_pyarrow

    try:
        require_pyarrow()
    except ManipError as exc:
        _echo(f"{PROG} sweep: error: {exc}", err=True)
        raise typer.Exit(1) from None
    if output is None or str(output) == "-":
        terminal = _isatty(sys.stdout)
    else:
        try:
            terminal = not output.is_file() and output.exists() and _path_is_terminal(output)
        except OSError:
            terminal = False  # open_output says what is wrong with it
    if terminal:
        _echo(
            f"{PROG} sweep: error: --format parquet is binary and the output is a terminal; "
            "write it to a file (-o FILE.parquet) or a pipe",
            err=True,
        )
        raise typer.Exit(1)


def _isatty(stream: Any) -> bool:
    try:
        return bool(stream is not None and stream.isatty())
    except (AttributeError, ValueError, OSError):
        return False


def _path_is_terminal(path: Path) -> bool:
    """Whether ``path`` (an existing special file: ``/dev/tty``, ``/dev/stdout``) is a terminal."""
    import stat

    if not stat.S_ISCHR(os.stat(path).st_mode):
        return False
    fd = os.open(path, os.O_WRONLY | os.O_NOCTTY | os.O_NONBLOCK)
    try:
        return os.isatty(fd)
    finally:
        os.close(fd)


def _sweep_grid_of(texts: list[str]) -> list[Any]:
    """The :class:`~manipcli.sweep.Vary` of each ``--vary``, the grid bounded (usage errors)."""
    from .sweep import Vary, check_grid

    specs = []
    for text in texts:
        try:
            specs.append(Vary.parse(text))
        except ValueError as exc:  # its message starts with the text: "'j1=0:1' is not ..."
            fail_usage("--vary", text, str(exc).removeprefix(f"{text!r}: ").removeprefix(f"{text!r} is "))
    try:
        check_grid(specs)
    except ValueError as exc:
        fail_usage("--vary", None, str(exc))
    return specs


def _sweep_of(
    loaded: Any,
    texts: list[str],
    specs: list[Any],
    solved: list[str],
    tol: float,
    polytopes: bool,
    shown: str,
    points: Any = None,
    task: str = "all",
) -> Any:
    """The :class:`~manipcli.sweep.Sweep` of ``manip sweep``: a choice of joints that does not
    fit the mechanism is a usage error (of ``--vary`` or ``--solve``), a fault of the file an error."""
    from .sweep import Sweep, VaryError, varied_indices

    joint_axes = [a for a, v in enumerate(specs) if not v.joint.startswith("object.")]  # object.*: a task-space sweep
    try:
        varied_indices(loaded.kinematics.structure.joint_names, [specs[a] for a in joint_axes], place=f"in {shown}")
    except VaryError as exc:  # a joint the mechanism does not have, or one varied twice
        fail_usage("--vary", texts[joint_axes[exc.vary]] if exc.vary is not None else None, str(exc))
    try:
        return Sweep(loaded, specs, tol=tol, solve=solved, solve_option="--solve", polytopes=polytopes, points=points, task=task)
    except VaryError as exc:  # the choice of joints does not fit the mechanism
        said = str(exc)
        flag = "--solve" if said.startswith("--solve: ") else "--vary" if points is None else "--points"
        fail_usage(flag, None, f"{said.removeprefix('--solve: ')} ({shown})")
    except ManipError as exc:
        _fail(exc, shown)


def _broken_pool() -> type[BaseException]:
    """``concurrent.futures``' ``BrokenProcessPool``, imported only when an exception is being
    handled (an ``except`` clause is evaluated then): a sweep in this process alone does not load
    the process pool's modules at start-up."""
    from concurrent.futures.process import BrokenProcessPool

    return BrokenProcessPool


def _run_sweep(
    sw: Any,
    format: SweepFormat,
    jobs: int,
    output: Path | None,
    plot: Path | None,
    plot_value: str,
    plot_log: bool,
    shown: str,
    scheduler: str | None = None,
) -> None:
    """Run ``sw`` (in ``jobs`` workers at most, or on the dask.distributed ``scheduler``) and
    write its rows to ``output``, its map to ``plot``, its notes to standard error; the workers
    end with it, whatever happens."""
    import contextlib
    import tempfile

    from .output import open_output
    from .result import for_stream
    from .sweep import start_workers, sweep_pieces, worker_count
    from .sweep.rows import text_separator
    from .sweep.workers import sweep_warm_up
    from .terminal import output_encoding

    executor = None
    progress, advance, analysed = _progress(sw.size)
    kind = format.value if format in (SweepFormat.csv, SweepFormat.parquet) else "json"
    try:
        # workers that end with this process, even killed (a killed sweep leaves nothing running),
        # started with the stop signals held: one that comes meanwhile acts once they are all up
        workers = worker_count(jobs, sw)
        if scheduler is not None:
            from .sweep.workers import cluster_executor

            executor = cluster_executor(scheduler)
        elif workers > 1:
            with _stop_signals_held():
                executor = start_workers(workers, sweep_warm_up(sw))
        with contextlib.ExitStack() as stack:
            # the rows are kept in a temporary file only when a map is drawn from them
            binary = kind == "parquet"
            tee: Any = None
            if plot:
                kwargs: dict[str, Any] = {"mode": "w+b"} if binary else {"mode": "w+", "encoding": "utf-8"}
                tee = stack.enter_context(tempfile.TemporaryFile(**kwargs))
            with progress, open_output(output, binary=binary) as out:
                joined = None if binary else text_separator(format.value)  # a chunk's rows joined where it is made
                chunks = sw.watched(
                    sw.chunk_rows(kind, progress=advance, executor=executor, analysed=analysed, joined=joined), kind
                )
                if binary:
                    _write_parquet(sw, chunks, [out] if tee is None else [out, tee])
                else:
                    encoding = output_encoding(to_file=output is not None and str(output) != "-")
                    for piece in sweep_pieces(format.value, sw, chunks):  # a write per chunk
                        out.write(for_stream(piece, encoding, json=kind == "json"))
                        if tee is not None:
                            tee.write(piece)
            if plot is not None and tee is not None:
                from .figure import save_figure
                from .sweep import read_sweep
                from .sweepmap import plot_sweep as draw
                from .sweepmap import sweep_units

                tee.seek(0)
                rows = read_sweep(tee, name=str(plot))
                fig = draw(rows, value=plot_value, name=sw.mech.name, units=sweep_units(sw.mech), log=plot_log)
                save_figure(fig, plot)
        for note in sw.notes:
            _echo(f"{shown}: warning: {note}", err=True)
    except ManipError as exc:
        _fail(exc, shown)
    except _broken_pool():  # a worker was killed from outside (the OOM killer, kill -9)
        _echo(f"{shown}: error: a worker process of the sweep ended abruptly", err=True)
        raise typer.Exit(1) from None
    finally:
        if executor is not None:
            # the chunks not started are cancelled (an error, a signal); the running ones end (a
            # stop signal meanwhile acts once they have)
            with _stop_signals_held():
                executor.shutdown(wait=True, cancel_futures=True)


def _write_parquet(sw: Any, chunks: Iterable[Any], streams: list[Any]) -> None:
    """The chunks of ``sw`` as a Parquet file to each of ``streams``, its footer with the
    sweep's notes; after a failure, no footer is written."""
    from .sweep.rows import ParquetRows, header_dict, row_format

    fmt, header = row_format(sw), header_dict(sw)
    writers = [ParquetRows(stream, fmt, header) for stream in streams]
    try:
        for chunk in chunks:
            for writer in writers:
                writer.write(chunk)
        for writer in writers:
            writer.close(sw.notes)
    except BaseException:
        for writer in writers:
            writer.abandon()
        raise


def _progress(
    total: int,
) -> tuple[AbstractContextManager[Any], Callable[[int], None] | None, Callable[[int], None] | None]:
    """Rich progress bars on standard error for long runs, when it is a terminal: the points
    closed and the points analysed, each as it happens, with its rate in points per second and
    the time left (:func:`manipcli.progress.sweep_bars`)."""
    import contextlib

    if total < 2000 or not sys.stderr.isatty():
        return contextlib.nullcontext(), None, None
    from .progress import sweep_bars

    return sweep_bars(total)


# --- pictures ----------------------------------------------------------------------------------


class Part(StrEnum):
    translation = "translation"
    rotation = "rotation"


IMAGE = Annotated[
    Path,
    typer.Option(
        "--output", "-o", metavar="IMAGE", parser=output_path, help="Image to write: .png, .svg or .pdf.", show_default=False
    ),
]
SIZE = Annotated[
    str | None, typer.Option(metavar="W,H", help="Figure size: width and height in inches.", show_default=False)
]
DPI = Annotated[float, typer.Option(metavar="DPI", help="Pixels per inch of a PNG. (default: 150)", show_default=False)]


def _parsed(parse: Callable[[Any], Any], value: Any, flag: str) -> Any:
    """A value parsed by a library function; its ``ValueError`` is a usage error of ``flag``."""
    try:
        return parse(value)
    except ValueError as exc:
        fail_usage(flag, None, str(exc))


def _image(output: Path, dpi: float) -> None:
    from .figure import image_format

    try:
        image_format(output)
    except ManipError as exc:
        fail_usage("--output", str(output), str(exc).removeprefix(f"{output}: "))
    if not 1 <= dpi <= 2000:
        fail_usage("--dpi", f"{dpi:g}", "must be between 1 and 2000")


def _need_matplotlib(command: str) -> None:
    from .figure import require_matplotlib

    try:
        require_matplotlib()
    except ManipError as exc:
        _echo(f"{PROG} {command}: error: {exc}", err=True)
        raise typer.Exit(1) from None


@app.command(cls=Command)
def plot(
    files: Annotated[list[str], typer.Argument(metavar="FILE", help="Mechanism files, drawn side by side.")],
    output: IMAGE,
    ellipse: Annotated[
        list[str] | None,
        typer.Option(
            "--ellipse",
            "-e",
            metavar="INDEX",
            help="Index to draw (repeat or comma-separate): "
            + ", ".join(INDEX_NAMES)
            + ", all, none; internal_force (a file with stiffness: arrows at the contacts, not in all). "
            "(default: kinematic, active_force, passive_force)",
            show_default=False,
        ),
    ] = None,
    scale: Annotated[
        list[str] | None,
        typer.Option(
            metavar="SCALE",
            help="Length units per unit of twist or wrench: NUMBER for every ellipse, or INDEX=NUMBER "
            "(repeatable). (default: a round number per index, shared by all panels)",
            show_default=False,
        ),
    ] = None,
    part: Annotated[
        Part,
        typer.Option(
            metavar="PART",
            help="translation or rotation: the components drawn of a spatial twist or wrench "
            "(a planar one: translation).",
        ),
    ] = Part.translation,
    size: SIZE = None,
    dpi: DPI = 150.0,
    labels: Annotated[bool, typer.Option("--labels/--no-labels", help="Write joint names and p.")] = True,
    axes: Annotated[
        bool, typer.Option("--axes/--no-axes", help="Draw the projected principal vectors as diameters.")
    ] = True,
    info: Annotated[bool, typer.Option("--info/--no-info", help="Write the eigenvalues in each panel.")] = True,
    tol: Annotated[float, typer.Option(metavar="T", help="Relative tolerance of the rank decisions.")] = DEFAULT_TOL,
    polytopes: Annotated[
        bool,
        typer.Option(
            "--polytopes/--no-polytopes",
            help="Also draw the velocity and force polytopes of the actuator limits (velocity_limit, "
            "torque_limit) with the kinematic and active_force ellipses, on their scales.",
        ),
    ] = False,
    polytope: Annotated[
        bool | None, typer.Option("--polytope/--no-polytope", hidden=True, help="Deprecated: --polytopes.")
    ] = None,
    own_scales: Annotated[
        bool,
        typer.Option(
            "--own-scales/--shared-scales",
            help="Give each panel its own limits and ellipse scales (a small mechanism beside a large one); "
            "default: shared by all panels.",
        ),
    ] = False,
    view: Annotated[
        str | None,
        typer.Option(
            metavar="ELEV,AZIM",
            help="Camera of the 3D panels, elevation and azimuth in degrees. (default: 30,-60)",
            show_default=False,
        ),
    ] = None,
) -> None:
    """Draw planar or spatial mechanisms with their manipulability ellipses, side by side on shared scales."""
    from .figure import parse_size
    from .picture import parse_ellipses, parse_scales, parse_view

    _image(output, dpi)
    _not_an_input(output, files)
    figsize = _parsed(parse_size, size, "--size")
    camera = _parsed(parse_view, view, "--view")
    names = _parsed(parse_ellipses, ellipse, "--ellipse")
    scales = _parsed(parse_scales, scale, "--scale")
    _check_tol(tol)
    polytopes = _polytopes_flag(polytopes, polytope)
    _need_matplotlib("plot")
    from .figure import save_figure
    from .picture import plot_mechanisms

    results = analyze_all(files, tol, polytopes)
    _not_an_input(output, _read_for_limbs())
    _check_part(part, results)
    try:
        fig = plot_mechanisms(
            results, ellipses=names, scale=scales, part=part.value, labels=labels, semi_axes=axes, info=info,
            size=figsize, polytope=polytopes, own_scales=own_scales, view=camera,
        )
        save_figure(fig, output, dpi=dpi)
    except FileError as exc:
        _fail(exc, str(output))
    except ManipError as exc:
        _echo(f"{PROG} plot: error: {exc}", err=True)
        raise typer.Exit(1) from None


def _polytopes_flag(polytopes: bool, polytope: bool | None) -> bool:
    """``--polytopes``, or the deprecated ``--polytope`` of an earlier version (with a warning)."""
    if polytope is None:
        return polytopes
    say(f"{PROG} plot: warning: --{'' if polytope else 'no-'}polytope is deprecated: use --{'' if polytope else 'no-'}polytopes")
    return polytope


def _check_part(part: Part, results: "list[Result]") -> None:
    """``--part rotation`` is a usage error for a planar mechanism (its rotation is one number)."""
    if part is not Part.rotation:
        return
    planar = [r.file for r in results if r.mechanism.planar]
    if planar:
        fail_usage(
            "--part",
            part.value,
            f"{planar[0]} is planar: the rotational part of a planar twist or wrench is a single "
            "number (wz or mz); draw --part translation",
        )


# --- design ------------------------------------------------------------------------------------


class DesignFormat(StrEnum):
    csv = "csv"
    json = "json"
    jsonl = "jsonl"


@app.command(cls=Command)
def design(
    file: Annotated[str, typer.Argument(metavar="FILE", help="Mechanism file (DH, URDF-form or URDF limbs).")],
    param: Annotated[
        list[str],
        typer.Option("--param", metavar="NAME=START:STOP:N", help="A design parameter LIMB.JOINT.KEY (DH a, d, alpha, theta; URDF form origin.x|y|z|roll|pitch|yaw, axis.x|y|z) or LIMB.base.x|y|z; repeat for a grid."),
    ],
    vary: Annotated[
        list[str],
        typer.Option("--vary", metavar="JOINT=START:STOP:N", help="The configurations of each design, as manip sweep's --vary."),
    ],
    format: Annotated[
        DesignFormat, typer.Option("--format", "-f", metavar="FORMAT", help="csv, json or jsonl: a row per design.")
    ] = DesignFormat.csv,
    solve: Annotated[
        list[str] | None,
        typer.Option("--solve", metavar="JOINT[,JOINT...]", help="Actuated joints the closure solves as well."),
    ] = None,
    task: Annotated[
        Task,
        typer.Option("--task", metavar="TASK", help="all; translation or rotation: the kinematic index projected for the GCI."),
    ] = Task.all,
    threshold: Annotated[
        float, typer.Option("--threshold", metavar="X", help="Good-conditioned: 1/kappa above X (0 to 1).")
    ] = 0.5,
    tol: TOL = DEFAULT_TOL,
    scheduler: Annotated[
        str | None,
        typer.Option("--scheduler", metavar="ADDRESS", help="Run the designs on this dask.distributed scheduler (the extra dask)."),
    ] = None,
    output: OUTPUT = None,
) -> None:
    """Global indices of each design of a grid of design parameters: GCI, workspace, mean volumes."""
    from .design import MAX_DESIGN_POINTS, Param, ParamError, check_params, design_rows

    _check_tol(tol)
    if not 0 <= threshold <= 1:
        fail_usage("--threshold", str(threshold), "must be from 0 to 1")
    if file == "-":
        fail_usage("FILE", "-", "a design sweep reads its mechanism from a file")
    params = []
    for text in param:
        try:
            params.append(Param.parse(text))
        except ParamError as exc:
            fail_usage("--param", text, str(exc).removeprefix(f"{text!r}: ").removeprefix(f"{text!r} is "))
    specs = _sweep_grid_of(vary)
    import math as _math

    points = _math.prod(v.n for v in specs)
    try:
        check_params(params, points)
    except ParamError as exc:
        fail_usage("--param", None, f"{exc} (MAX_DESIGN_POINTS = {MAX_DESIGN_POINTS:,})" if "configurations" in str(exc) else str(exc))
    _not_an_input(output, [file])
    from .api import load

    try:
        loaded = load(file)
    except ManipError as exc:
        _fail(exc, file)
    _file_warnings(loaded.warnings)
    import yaml

    data = yaml.safe_load(Path(file).read_text(encoding="utf-8"))
    solved = [name.strip() for text in solve or [] for name in text.split(",") if name.strip()]
    _sweep_of(loaded, vary, specs, solved, tol, False, file, None, task.value)  # the choice of joints, checked once
    try:
        rows = design_rows(
            data, file, params, specs, tol=tol, solve=solved, task=task.value, threshold=threshold, scheduler=scheduler
        )
    except ManipError as exc:
        from .design import ParamMismatch, located  # a parameter's limb, joint or key: its file:line:col

        _fail(located(exc, file) if isinstance(exc, ParamMismatch) else exc, file)
    _write(_design_text(format.value, rows, params, specs, file, loaded.mechanism.name, task.value, threshold), output)
    seen: set[str] = set()
    for row in rows:
        for note in row.notes:
            if note not in seen:
                seen.add(note)
                _echo(f"{file}: warning: design {row.design}: {note}", err=True)


def _design_text(format: str, rows: Any, params: Any, specs: Any, file: str, name: str, task: str, threshold: float) -> str:
    """The rows of ``manip design`` as CSV, JSON lines or one JSON document."""
    from .design import design_columns, design_header, row_csv, row_dict
    from .output import csv_line
    from .result import dumps

    if format == "csv":
        return csv_line(design_columns(params)) + "\n" + "".join(row_csv(r) + "\n" for r in rows)
    if format == "jsonl":
        return "".join(dumps(row_dict(r, params), indent=None).rstrip("\n") + "\n" for r in rows)
    doc = design_header(file, name, params, specs, task, threshold)
    doc["designs"] = [row_dict(r, params) for r in rows]
    return dumps(doc).rstrip("\n") + "\n"


@app.command("plot-design", cls=Command)
def plot_design(
    table: Annotated[Path, typer.Argument(metavar="DESIGN", help="A file written by manip design (CSV, JSON or JSON lines).")],
    output: Annotated[Path, typer.Option("--output", "-o", metavar="IMAGE", parser=_path_of("--output"), help="Image file (.png, .svg, .pdf).")],
    value: Annotated[str, typer.Option("--value", metavar="COLUMN", help="The global index to map.")] = "gci",
    x: Annotated[str | None, typer.Option("--x", metavar="PARAM", help="Design parameter across (default the first).")] = None,
    y: Annotated[str | None, typer.Option("--y", metavar="PARAM", help="Design parameter up (default the second).")] = None,
) -> None:
    """Atlas of a design sweep: a global index over two design parameters, the best design marked."""
    from .design import read_design
    from .figure import PlotError, save_figure

    _not_an_input(output, [str(table)])
    try:
        text = table.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        _echo(f"{table}: error: cannot read it ({exc})", err=True)
        raise typer.Exit(1) from None
    try:
        rows = read_design(text, str(table))
    except ManipError as exc:
        _echo(str(exc) if str(exc).startswith(str(table)) else f"{table}: error: {exc}", err=True)
        raise typer.Exit(1) from None
    _need_matplotlib("plot-design")
    from .designmap import plot_design as draw

    try:
        fig = draw(rows, value=value, x=x, y=y, name=rows.name)
        save_figure(fig, output)
    except PlotError as exc:
        _echo(f"{table}: error: {exc}", err=True)
        raise typer.Exit(1) from None
    except ManipError as exc:
        _fail(exc, str(output))


@app.command("plot-sweep", cls=Command)
def plot_sweep(
    sweep: Annotated[Path, typer.Argument(metavar="SWEEP", help="A sweep written by manip sweep (CSV, JSON, JSON lines or Parquet).")],
    output: IMAGE,
    value: Annotated[
        str,
        typer.Option(metavar="COLUMN", help="Column to map: INDEX.STAT, STAT one of min, max, isotropy, volume."),
    ] = "kinematic.isotropy",
    x: Annotated[str | None, typer.Option("--x", metavar="JOINT", help="Varied joint on the horizontal axis.")] = None,
    y: Annotated[str | None, typer.Option("--y", metavar="JOINT", help="Varied joint on the vertical axis.")] = None,
    workspace: Annotated[
        bool, typer.Option("--workspace", help="Place points at the reference point (object.x, object.y).")
    ] = False,
    log: Annotated[bool, typer.Option("--log", help="Logarithmic colour scale.")] = False,
    title: Annotated[
        str | None, typer.Option(metavar="TEXT", help="Title. (default: the value)", show_default=False)
    ] = None,
    size: SIZE = None,
    dpi: DPI = 150.0,
    at: Annotated[
        list[str] | None,
        typer.Option(
            "--at", metavar="JOINT=VALUE",
            help="Draw only the points where a varied joint has this value (repeatable): a slice of a "
            "sweep over more joints than the axes.",
            show_default=False,
        ),
    ] = None,
) -> None:
    """Heat map of one scalar of a sweep over two varied joints or the workspace; unreachable points in grey."""
    from .figure import parse_size
    from .sweepmap import AxisChoiceError, parse_at

    _image(output, dpi)
    _not_an_input(output, [str(sweep)])
    held = _parsed(parse_at, at, "--at")
    figsize = _parsed(parse_size, size, "--size")
    _check_axes(workspace, x, y)
    from .figure import save_figure
    from .sweep.rows import column_problem, read_sweep
    from .sweepmap import plot_sweep as draw

    def fail(exc: ManipError) -> NoReturn:
        _echo(f"{sweep}: error: {str(exc).removeprefix(f'{sweep}: ')}", err=True)
        raise typer.Exit(1) from None

    try:
        table = read_sweep(sweep)  # once, in whichever format manip sweep wrote it
    except ManipError as exc:
        fail(exc)
    problem = column_problem(list(table.rows[0]), value, x, y, str(sweep)) if table.rows else None
    if problem is not None:
        fail_usage(*problem)
    _need_matplotlib("plot-sweep")
    try:
        name = table.name or sweep.name
        fig = draw(
            table, value=value, x=x, y=y, workspace=workspace, log=log, size=figsize, title=title, name=name, at=held
        )
        save_figure(fig, output, dpi=dpi)
    except FileError as exc:
        _fail(exc, str(sweep))
    except AxisChoiceError as exc:  # the axes or slice chosen (or not): the user's choice, exit 2
        fail_usage(exc.flag, exc.value, str(exc))
    except ManipError as exc:
        fail(exc)


def _check_axes(workspace: bool, x: str | None, y: str | None) -> None:
    """The axes of ``manip plot-sweep``: the workspace, or both joints (two), or neither."""
    if workspace and (x is not None or y is not None):
        fail_usage("--workspace", None, "places points by position; it takes no --x or --y")
    if (x is None) != (y is None):
        fail_usage("--x" if x is not None else "--y", None, "name the joints of both axes (--x and --y), or of neither")
    if x is not None and x == y:
        fail_usage("--y", y, "the horizontal and the vertical axis name the same joint")


# --- entry point -------------------------------------------------------------------------------


def internal_error(exc: BaseException) -> NoReturn:
    """Exit 1 with one line for an exception that is a bug (re-raised when ``MANIP_DEBUG`` is set)."""
    if os.environ.get("MANIP_DEBUG"):
        raise exc
    _echo(
        f"manip: internal error: {type(exc).__name__}: {exc} (this is a bug; set MANIP_DEBUG=1 to see where)",
        err=True,
    )
    sys.exit(1)


class _Stopped(BaseException):
    """Raised in the main thread by the handler of ``SIGTERM`` or ``SIGHUP``: like the
    ``KeyboardInterrupt`` of ``SIGINT``, it unwinds every ``with`` and ``finally`` (temporary
    files removed, workers shut down), and no ``except Exception`` stops it."""

    def __init__(self, signum: int):
        super().__init__(signum)
        self.signum = signum


#: The signals that stop a command as Ctrl-C (``SIGINT``, handled by Python and typer) does.
_STOP_SIGNALS = ("SIGTERM", "SIGHUP")

#: errno names of an OSError that is the user's situation (a full disk, a device that fails),
#: should one reach :func:`main` unconverted (``typer.echo`` to a full standard output).
_IO_ERRNOS = ("ENOSPC", "EDQUOT", "EFBIG", "EIO", "EROFS", "EBADF")


def _on_stop_signal(signum: int, frame: Any) -> None:
    import contextlib
    import signal

    for name in _STOP_SIGNALS:  # a second signal waits for the clean-up of the first
        with contextlib.suppress(ValueError, OSError):
            signal.signal(getattr(signal, name), _while_stopping)
    raise _Stopped(signum)


def _while_stopping(signum: int, frame: Any) -> None:
    """Handler of a stop signal once stopping: the clean-up under way goes on (SIGKILL still ends all)."""


def _catch_stop_signals() -> dict[int, Any]:
    """Install the handler of :data:`_STOP_SIGNALS` (not where it is ignored, as under ``nohup``);
    returns the handlers it replaced. Only the main thread can."""
    import signal
    import threading

    if threading.current_thread() is not threading.main_thread():
        return {}
    previous = {}
    for name in _STOP_SIGNALS:
        signum = getattr(signal, name, None)
        if signum is None:
            continue
        old = signal.getsignal(signum)
        if old is signal.SIG_IGN:
            continue
        previous[signum] = old
        signal.signal(signum, _on_stop_signal)
    return previous


def _stop_signals_held() -> AbstractContextManager[None]:
    """Hold ``SIGINT`` and the :data:`_STOP_SIGNALS` during a ``with`` block (processes being
    started or joined): one that comes meanwhile is acted on as the block ends, where its
    exception unwinds the caller, not inside ``os.fork``'s hooks, where Python drops it.

    Two holds: the signals are blocked in this thread (processes forked meanwhile start with
    them blocked, see :func:`manipcli.sweep.start_workers`), and their Python handlers only
    note them (another thread may still receive one, and Python runs handlers in this one)."""
    import contextlib
    import signal
    import threading
    from collections.abc import Iterator

    @contextlib.contextmanager
    def held() -> Iterator[None]:
        if threading.current_thread() is not threading.main_thread():
            yield
            return
        signums = [getattr(signal, n) for n in ("SIGINT", *_STOP_SIGNALS) if hasattr(signal, n)]
        came: list[int] = []
        handlers = {}
        for signum in signums:
            handler = signal.getsignal(signum)
            if callable(handler):  # not where it is ignored or left to the system
                handlers[signum] = handler
                signal.signal(signum, lambda n, frame: came.append(n))
        mask = signal.pthread_sigmask(signal.SIG_BLOCK, signums) if hasattr(signal, "pthread_sigmask") else None
        try:
            yield
        finally:
            for signum, handler in handlers.items():
                signal.signal(signum, handler)
            if mask is not None:
                signal.pthread_sigmask(signal.SIG_SETMASK, mask)  # a pending one now runs its own handler
            if came and came[0] in handlers:
                handlers[came[0]](came[0], None)

    return held()


def _restore_signals(previous: dict[int, Any]) -> None:
    import contextlib
    import signal

    for signum, handler in previous.items():
        with contextlib.suppress(ValueError, OSError, TypeError):
            signal.signal(signum, signal.SIG_DFL if handler is None else handler)


def _stdout_unwritable() -> bool:
    """Whether what standard output still buffers cannot be written (it is then dropped, so that
    the exit does not fail on it again)."""
    from .output import discard_stdout

    try:
        sys.stdout.flush()
    except (OSError, ValueError):
        discard_stdout()
        return True
    except ManipError:  # closed (output.ClosedOutput)
        return True
    return False


def main(args: list[str] | None = None) -> None:
    """Entry point of ``manip``: no traceback reaches the user unless ``MANIP_DEBUG`` is set.

    Exit status: 0 done, 1 an error (the input's, the output's: a full disk, a read-only or
    missing directory, a closed standard output), 2 a usage error, 128 + the signal when
    stopped by ``SIGINT`` (130), ``SIGHUP`` (129) or ``SIGTERM`` (143); those three clean up
    alike (no temporary file left, the workers of a sweep shut down).
    """
    import signal

    from .output import guard_standard_streams

    guard_standard_streams()
    previous = _catch_stop_signals()
    try:
        app(args=args)
    except ManipError as exc:  # the commands report their own; a write to a closed stdout may not
        report(exc, "manip")
        sys.exit(1)
    except KeyboardInterrupt:
        sys.exit(130)
    except _Stopped as exc:
        say(f"manip: stopped by {signal.Signals(exc.signum).name}")
        sys.exit(128 + exc.signum)
    except OSError as exc:
        import errno

        if exc.errno not in {getattr(errno, n) for n in _IO_ERRNOS if hasattr(errno, n)}:
            internal_error(exc)
        target = "<stdout>" if _stdout_unwritable() else "manip"
        say(f"{target}: error: cannot write the output: {exc.strerror or exc}")
        sys.exit(1)
    except Exception as exc:
        internal_error(exc)
    finally:
        _restore_signals(previous)
