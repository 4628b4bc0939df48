"""Serial chains of URDF files, as the joints of a limb in the ``convention: urdf`` form.

:func:`read_chain` walks a URDF tree from a tip link up to a base link and returns each joint
on the way as a plain dict (name, type, origin, axis, value, child link, mimic, limits), in the
units of the mechanism file; :func:`limb_yaml` writes such a chain as a limb to paste under
``limbs:``. The URDF is read by yourdfpy (the extra ``manipcli[urdf]``), a ``.xacro`` file is
expanded by xacro first; both are imported only here, when a file is read. Link ``k``'s frame is
link ``k - 1``'s frame times ``Origin_k`` times the joint's motion (a rotation by ``theta`` about
``axis`` or a translation by ``d`` along it), which is URDF's own convention.
"""

from __future__ import annotations

import contextlib
import difflib
import io
import math
import numbers
import os
import shlex
from collections.abc import Iterable, Iterator, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .errors import ManipError
from .extras import install_hint

KINDS = {"revolute": "revolute", "continuous": "revolute", "prismatic": "prismatic", "fixed": "fixed"}
MOVING = ("revolute", "continuous", "prismatic")
NUMBERS = {  # the number attributes of a <joint>'s elements, with how many numbers each holds
    "origin": {"xyz": 3, "rpy": 3},
    "axis": {"xyz": 3},
    "limit": {"lower": 1, "upper": 1, "effort": 1, "velocity": 1},
    "mimic": {"multiplier": 1, "offset": 1},
}
EXTRA = "urdf"  # the optional dependencies of URDF files (pyproject.toml)

MAX_URDF_BYTES = 10 * 1024 * 1024
"""Largest URDF text read: a URDF file, each file a xacro file reads, and a xacro file's
expansion (10 MiB, as a mechanism file, :data:`manipcli.source.MAX_BYTES`, and a stored result;
a robot's kinematics takes a few hundred kilobytes at most: meshes are separate files)."""
MAX_XACRO_MACRO_CALLS = 100_000
"""Most macro calls in the expansion of one xacro file (a macro calling another twice, thirty
deep, would make a billion elements)."""
MAX_XACRO_SECONDS = 30.0
"""Longest expansion of one xacro file, in seconds of wall-clock time. The expansion runs in a
process of its own (:func:`_expand_apart`), so that one expression (``${9**9**9}``) that would
compute for ever, or fill the memory, is stopped: xacro evaluates ``${...}`` as Python."""
MAX_XACRO_MEMORY = 2 * 1024**3
"""Most memory (address space, bytes) of the process that expands a xacro file (2 GiB)."""


class UrdfError(ManipError):
    """A URDF file cannot give the chain asked for; ``file``, ``line`` (0: unknown) and ``message`` say why."""

    def __init__(self, file: str | Path, message: str, line: int = 0, col: int = 0):
        self.file, self.line, self.message = str(file), line, message
        where = f"{file}:{line}:{col}" if line and col else f"{file}:{line}" if line else str(file)
        super().__init__(f"{where}: {message}")


@dataclass(frozen=True)
class UrdfChain:
    """The joints from ``base_link`` to ``tip_link`` of a URDF file; ``links[k]`` is link ``k`` (0: the base)."""

    file: Path
    base_link: str
    tip_link: str
    joints: list[dict[str, Any]]
    links: list[str | None]  # None: the frame of a joint walked up, between its child and parent


def rpy_from_matrix(R: np.ndarray) -> tuple[float, float, float]:
    """Roll, pitch, yaw (radians) with ``R = Rz(yaw) Ry(pitch) Rx(roll)``, shape (3, 3) in.

    The pitch lies in [-pi/2, pi/2]. Near pitch = +-pi/2 only roll -/+ yaw is defined: the yaw is
    read from what is left of the first column (0 when nothing is), and the roll from the
    rotation that remains, so that the three reproduce ``R`` however close to the pole it is.
    """
    pitch = math.atan2(-R[2, 0], math.hypot(R[0, 0], R[1, 0]))
    yaw = math.atan2(R[1, 0], R[0, 0])
    cy, sy, cp, sp = math.cos(yaw), math.sin(yaw), math.cos(pitch), math.sin(pitch)
    Rz = np.array([[cy, -sy, 0.0], [sy, cy, 0.0], [0.0, 0.0, 1.0]])
    Ry = np.array([[cp, 0.0, sp], [0.0, 1.0, 0.0], [-sp, 0.0, cp]])
    Rx = (Rz @ Ry).T @ R
    roll = math.atan2(Rx[2, 1] - Rx[1, 2], Rx[1, 1] + Rx[2, 2])
    return roll, pitch, yaw


def _number(x: Any) -> float:
    return float(x) + 0.0  # a Python float, never -0.0


def _some(names: Iterable[str], at_most: int = 10) -> str:
    names = list(names)
    shown = ", ".join(names[:at_most])
    return shown + (f", ... ({len(names)} in all)" if len(names) > at_most else "") if names else "none"


@dataclass(frozen=True)
class XacroOptions:
    """What a ``.xacro`` file may read beyond its own directory tree (a file from the internet is
    as common as one's own, so by default nothing else): ``package_path``, directories of ROS
    packages (each a package, or holding packages) where ``$(find PKG)`` and ``package://PKG``
    look, besides ``ROS_PACKAGE_PATH`` and ``AMENT_PREFIX_PATH``, and whose trees its includes
    may read; ``args``, the values of ``$(arg NAME)``; ``env``, the environment variables that
    ``$(env NAME)`` and ``$(optenv NAME)`` may read."""

    package_path: tuple[Path, ...] = ()
    args: Mapping[str, str] = field(default_factory=dict)
    env: tuple[str, ...] = ()


#: How a message names each option: the key under a limb's ``urdf:``, and import-urdf's option.
_OPTION = {
    "package_path": "`package_path: [DIR]` under the limb's `urdf:` (manip import-urdf: --package-path DIR)",
    "args": "`xacro_args: {{{name}: VALUE}}` under the limb's `urdf:` (manip import-urdf: --xacro-arg {name}=VALUE)",
    "env": "`xacro_env: [{name}]` under the limb's `urdf:` (manip import-urdf: --xacro-env {name})",
}


class _Refused(Exception):
    """What a xacro file may not do (read outside its places, the environment), or an expansion too large."""


_FILES_READ: list[str] = []  # every URDF or xacro file this process has opened (files_read)


def files_read() -> list[str]:
    """The URDF and xacro files this process has read for limbs (the mechanism files' own
    inputs: an output may not replace one, :mod:`manipcli.cli`)."""
    return list(_FILES_READ)


def _read_capped(path: Path) -> bytes:
    """The bytes of a URDF file, refused past :data:`MAX_URDF_BYTES` (before it is read)."""
    try:
        with open(path, "rb") as f:
            _FILES_READ.append(str(path))
            size = os.fstat(f.fileno()).st_size
            if size > MAX_URDF_BYTES:
                raise UrdfError(path, f"is {_mb(size)}: a URDF file may have at most {_mb(MAX_URDF_BYTES)}")
            data = f.read(MAX_URDF_BYTES + 1)
    except OSError as e:
        raise UrdfError(path, f"cannot be read: {e.strerror or e}") from None
    if len(data) > MAX_URDF_BYTES:  # a file that grew, or a device
        raise UrdfError(path, f"is larger than {_mb(MAX_URDF_BYTES)}: a URDF file may have at most that")
    return data


def _mb(n: int) -> str:
    return f"{n:,} bytes" if n < 100_000 else f"{n / 1e6:.1f} MB ({n:,} bytes)"


def _packages(options: XacroOptions) -> list[Path]:
    """The directories where packages are looked for: the option's, then ``ROS_PACKAGE_PATH``'s,
    then each ``AMENT_PREFIX_PATH`` prefix's ``share``."""
    found = [Path(p) for p in options.package_path]
    found += [Path(p) for p in os.environ.get("ROS_PACKAGE_PATH", "").split(os.pathsep) if p]
    found += [Path(p) / "share" for p in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep) if p]
    return found


def _package_name(directory: Path) -> str | None:
    """The ``<name>`` of the ``package.xml`` of a directory (None: none there)."""
    try:
        text = (directory / "package.xml").read_text(encoding="utf-8", errors="replace")[:100_000]
    except OSError:
        return None
    import re

    m = re.search(r"<name>\s*([^<\s]+)\s*</name>", text)
    return m.group(1) if m else directory.name


def find_package(name: str, options: XacroOptions) -> Path | None:
    """The directory of the ROS package ``name`` in the package paths: a directory of the path
    that is the package (its ``package.xml`` names it), or a directory below one, at most three
    levels down, that is (packages are not looked into)."""
    for root in _packages(options):
        if _package_name(root) == name:
            return root
        level, seen = [root], 0
        for _ in range(3):
            below = []
            for d in level:
                try:
                    entries = sorted(e for e in d.iterdir() if e.is_dir() and not e.name.startswith("."))
                except OSError:
                    continue
                for e in entries:
                    seen += 1
                    if seen > 10_000:
                        break
                    found = _package_name(e)
                    if found == name:
                        return e
                    if found is None:
                        below.append(e)
            level = below
    return None


def _no_package(name: str, options: XacroOptions) -> str:
    where = ", ".join(str(p) for p in _packages(options)) or "none given"
    return (
        f"no package {name!r} in the package paths ({where}): name the directory that holds it with "
        f"{_OPTION['package_path']}, ROS_PACKAGE_PATH or AMENT_PREFIX_PATH"
    )


def urdf_target(file: str, directory: str, options: XacroOptions) -> Path:
    """The path of a URDF file named in a mechanism file: relative to ``directory`` (the
    mechanism file's), absolute, or ``package://PKG/PATH`` in the package paths."""
    if file.startswith("package://"):
        name, _, inner = file[len("package://") :].partition("/")
        found = find_package(name, options)
        if found is None:
            raise UrdfError(file, _no_package(name, options))
        return found / inner
    return Path(file if os.path.isabs(file) else os.path.join(directory, file))


def _inside(target: str, roots: list[str]) -> bool:
    real = os.path.realpath(target)
    return any(real == r or real.startswith(r.rstrip(os.sep) + os.sep) for r in roots)


@contextlib.contextmanager
def _xacro_sandbox(xacro: Any, path: Path, options: XacroOptions) -> Iterator[None]:
    """xacro as it may run on a file of unknown origin: its files (includes, ``load_yaml``) only
    inside the file's directory tree and the package paths, each at most :data:`MAX_URDF_BYTES`;
    ``$(find)`` and ``package://`` through the package paths; ``$(env)`` and ``$(optenv)`` only
    of the variables allowed; ``$(arg)`` only of those given or defaulted; at most
    :data:`MAX_XACRO_MACRO_CALLS` macro calls. xacro keeps its state in its modules: they are
    patched for the expansion and restored after."""
    from xacro import substitution_args as subst

    roots = [os.path.realpath(path.parent)] + [os.path.realpath(p) for p in _packages(options)]
    allowed_env = set(options.env)
    calls = [0]

    def package_file(spec: str) -> str:
        rest = spec[spec.index("package://") + len("package://") :]
        name, _, inner = rest.partition("/")
        found = find_package(name, options)
        if found is None:
            raise _Refused(f"package://{rest}: {_no_package(name, options)}")
        roots.append(os.path.realpath(found))  # a package's tree, wherever a link in the path leads
        return str(found / inner)

    def guarded_open(file: Any, mode: str = "r", *args: Any, **kwargs: Any) -> Any:
        name = os.fspath(file)
        if "package://" in name:
            name = package_file(name)
        shown = name.removeprefix(os.curdir + os.sep)
        if not _inside(name, roots):
            where = ", ".join(roots)
            raise _Refused(
                f"{shown} is outside the file's directory and the package paths ({where}): a xacro file "
                f"reads files only there (name the directory of another with {_OPTION['package_path']})"
            )
        if "r" not in mode or any(c in mode for c in "wax+"):
            raise _Refused(f"{shown}: a xacro file may not write files")
        f = open(name, mode, *args, **kwargs)  # noqa: SIM115 (the caller closes it)
        try:
            size = os.fstat(f.fileno()).st_size
        except OSError:
            size = 0
        if size > MAX_URDF_BYTES:
            f.close()
            raise _Refused(f"{shown} is {_mb(size)}: a file a xacro file reads may have at most {_mb(MAX_URDF_BYTES)}")
        return f

    def env(name: str, default: str | None = None, *, optional: bool = False) -> str:
        command = "optenv" if optional else "env"
        if name not in allowed_env:
            raise _Refused(
                f"$({command} {name}) reads the environment variable {name}: a xacro file may read only "
                f"those allowed; allow it with {_OPTION['env'].format(name=name)}"
            )
        if optional:
            return os.environ.get(name, default or "")
        if name not in os.environ:
            raise _Refused(f"$(env {name}): the environment variable {name} is not set")
        return os.environ[name]

    def optenv(name: str, default: str = "") -> str:
        return env(name, default, optional=True)

    def find(name: str) -> str:
        found = find_package(name, options)
        if found is None:
            raise _Refused(f"$(find {name}): {_no_package(name, options)}")
        roots.append(os.path.realpath(found))
        return str(found)

    def arg(name: str, args: Mapping[str, Any]) -> Any:
        if name not in args:
            raise _Refused(
                f"$(arg {name}) has no value: give it with {_OPTION['args'].format(name=name)}, or a "
                f"default in the file (<xacro:arg name='{name}' default='...'/>)"
            )
        return args[name]

    original_call = xacro.handle_macro_call

    def counted_call(*args: Any, **kwargs: Any) -> Any:
        calls[0] += 1
        if calls[0] > MAX_XACRO_MACRO_CALLS:
            raise _Refused(f"its expansion makes more than {MAX_XACRO_MACRO_CALLS:,} macro calls")
        return original_call(*args, **kwargs)

    saved_eval = {k: subst._eval_dict[k] for k in ("env", "optenv", "find")}
    patches = [
        (xacro, "open", guarded_open),
        (xacro, "handle_macro_call", counted_call),
        (subst, "_eval_env", env),
        (subst, "_eval_optenv", optenv),
        (subst, "_eval_find", find),
        (subst, "_eval_arg", arg),
    ]
    saved = [(module, attr, module.__dict__.get(attr, _MISSING)) for module, attr, _ in patches]
    try:
        for module, attr, value in patches:
            setattr(module, attr, value)
        subst._eval_dict.update(env=env, optenv=optenv, find=find)
        yield
    finally:
        for module, attr, value in saved:
            if value is _MISSING:
                delattr(module, attr)
            else:
                setattr(module, attr, value)
        subst._eval_dict.update(saved_eval)


_MISSING = object()


def _refusal(exc: BaseException | None, depth: int = 0) -> _Refused | None:
    """The :class:`_Refused` that ``exc`` is or wraps (xacro wraps errors in ``XacroException.exc``)."""
    if exc is None or depth > 20:
        return None
    if isinstance(exc, _Refused):
        return exc
    for inner in (getattr(exc, "exc", None), exc.__cause__, exc.__context__):
        if isinstance(inner, BaseException):
            found = _refusal(inner, depth + 1)
            if found is not None:
                return found
    return None


def _xml(path: Path, options: XacroOptions | None = None) -> tuple[bytes, bool]:
    """The URDF text of a file (a ``.xacro`` file expanded, see :class:`XacroOptions`), and
    whether its lines are the file's."""
    if path.suffix.lower() != ".xacro":
        return _read_capped(path), True
    try:
        import xacro
    except ImportError:
        urdf = path.name[: -len(".xacro")] + ("" if path.name.endswith(".urdf.xacro") else ".urdf")
        hint = f"{install_hint(EXTRA, 'xacro')}); or expand it first: xacro {shlex.quote(str(path))} > {shlex.quote(urdf)}"
        raise UrdfError(path, f"expanding a .xacro file needs the package xacro ({hint}") from None
    del xacro  # found; it is imported again in the process that expands the file
    options = options or XacroOptions()
    _read_capped(path)  # readable, and not too large
    data = _expand_apart(path, options).encode("utf-8")
    if len(data) > MAX_URDF_BYTES:
        raise UrdfError(path, f"its expansion by xacro is {_mb(len(data))}: a URDF may have at most {_mb(MAX_URDF_BYTES)}")
    return data, False


def _expand_here(path: Path, options: XacroOptions) -> str:
    """The expansion of a xacro file in this process, in its sandbox (:func:`_xacro_sandbox`);
    raises :class:`UrdfError` for a fault of the file."""
    import xacro

    try:
        with _xacro_sandbox(xacro, path, options):
            return str(xacro.process_file(str(path), mappings={k: str(v) for k, v in options.args.items()}).toxml())
    except Exception as e:  # xacro raises many kinds; each is a fault of the file
        if _wraps(e, MemoryError):  # xacro wraps what an expression raised
            raise UrdfError(path, f"xacro cannot expand it: its expansion needs more than {_mb(MAX_XACRO_MEMORY)} of memory") from None
        refused = _refusal(e)
        raise UrdfError(path, f"xacro cannot expand it: {refused if refused is not None else e}") from None


def _wraps(exc: BaseException | None, kind: type[BaseException], depth: int = 0) -> bool:
    """Whether ``exc`` is, or wraps (xacro's ``.exc``, a cause, a context), a ``kind``."""
    if exc is None or depth > 10:
        return False
    if isinstance(exc, kind):
        return True
    inner = [getattr(exc, "exc", None), exc.__cause__, exc.__context__]
    return any(_wraps(e, kind, depth + 1) for e in inner if isinstance(e, BaseException))


def _expand_apart(path: Path, options: XacroOptions) -> str:
    """The expansion of a xacro file (:func:`_expand_here`) in a child process, stopped past
    :data:`MAX_XACRO_SECONDS` and limited to :data:`MAX_XACRO_MEMORY`: xacro evaluates every
    ``${...}`` as Python, and one expression can compute for ever or fill the memory. The
    child reads the request (the file, the options, the limits of this module) as JSON on
    standard input and writes the expansion or the fault as JSON; it ends with this process
    (an interruption here kills it)."""
    import json
    import subprocess
    import sys

    request = {
        "path": str(path),
        "package_path": [str(p) for p in options.package_path],
        "args": {k: str(v) for k, v in options.args.items()},
        "env": list(options.env),
        "limits": {
            "MAX_URDF_BYTES": MAX_URDF_BYTES,
            "MAX_XACRO_MACRO_CALLS": MAX_XACRO_MACRO_CALLS,
            "MAX_XACRO_MEMORY": MAX_XACRO_MEMORY,
        },
        "memory": MAX_XACRO_MEMORY,
    }
    env = {**os.environ, "OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}
    try:
        done = subprocess.run(
            [sys.executable, "-c", "from manipcli.urdf import _expansion_child; _expansion_child()"],
            input=json.dumps(request), capture_output=True, text=True, encoding="utf-8",
            timeout=MAX_XACRO_SECONDS, env=env, check=False,
        )
    except subprocess.TimeoutExpired:
        raise UrdfError(path, f"xacro cannot expand it within {MAX_XACRO_SECONDS:g} s (an expression that "
                        "computes for ever, such as ${9**9**9}?): expand it first with xacro and read the URDF") from None
    try:
        answer = json.loads(done.stdout)
    except ValueError:
        answer = None
    if not isinstance(answer, dict) or not ("urdf" in answer or "error" in answer):
        if done.returncode < 0 or "MemoryError" in done.stderr:
            reason = f"its expansion needs more than {_mb(MAX_XACRO_MEMORY)} of memory"
        else:
            reason = "the process that expands it failed"
        raise UrdfError(path, f"xacro cannot expand it: {reason}")
    if "error" in answer:
        raise UrdfError(path, str(answer["error"]))
    return str(answer["urdf"])


def _expansion_child() -> None:
    """The child process of :func:`_expand_apart`: the request from standard input, the
    expansion (``{"urdf": text}``) or the fault (``{"error": message}``) to standard output."""
    import json
    import resource
    import sys

    request = json.loads(sys.stdin.read())
    memory = int(request["memory"])
    with contextlib.suppress(ValueError, OSError):
        resource.setrlimit(resource.RLIMIT_AS, (memory, memory))
    module = sys.modules[__name__]
    for name, value in request["limits"].items():
        setattr(module, name, int(value))
    options = XacroOptions(
        package_path=tuple(Path(p) for p in request["package_path"]),
        args=dict(request["args"]),
        env=tuple(request["env"]),
    )
    try:
        out: dict[str, str] = {"urdf": _expand_here(Path(request["path"]), options)}
    except UrdfError as exc:
        out = {"error": exc.message}
    except MemoryError:
        out = {"error": f"xacro cannot expand it: its expansion needs more than {_mb(memory)} of memory"}
    sys.stdout.write(json.dumps(out))


def _check_joints(path: Path, root: Any, lines: bool) -> dict[str, Any]:
    """The ``<joint>`` elements by name, once what yourdfpy would misread or fail on is ruled out.

    yourdfpy reads ``xyz="1 2 3 4"`` as ``1 2 3`` and ``nan`` as a number, and fails with a bare
    ``KeyError`` on a missing name: each is said here with the element and its line.
    """
    for el in [root, *root.iterfind("link")]:
        if not el.get("name"):
            raise UrdfError(path, f"<{el.tag}> has no name", el.sourceline if lines else 0)
    elements: dict[str, Any] = {}
    for el in root.iterfind("joint"):
        name, line = el.get("name"), el.sourceline if lines else 0
        where = f"<joint name={name!r}>" if name else "<joint>"
        if not name or not all(el.findtext(f"{end}[@link]") is not None for end in ("parent", "child")):
            what = "needs a <parent link> and a <child link>" if name else "has no name"
            raise UrdfError(path, f"{where}: {what}", line)
        elements.setdefault(name, el)
        for tag, attributes in NUMBERS.items():
            for attribute, n in attributes.items():
                text = None if el.find(tag) is None else el.find(tag).get(attribute)
                try:
                    x = [float(w) for w in ("0 " * n if text is None else text).split()]
                    finite = all(map(math.isfinite, x))
                except ValueError:
                    x, finite = [], True
                if len(x) != n or not finite:
                    what = f"{'three' if n == 3 else 'a'} {'' if finite else 'finite '}number{'s' * (n > 1)}"
                    raise UrdfError(path, f"{where}: <{tag} {attribute}>: {text!r} is not {what}", line)
    return elements


def _load(path: Path, options: XacroOptions | None = None) -> tuple[Any, dict[str, Any], bool]:
    """The yourdfpy model of a file (no meshes, no scene graph), its ``<joint>`` elements, whether lines are the file's."""
    try:
        import yourdfpy
        from lxml import etree
    except ImportError:
        raise UrdfError(path, f"reading URDF files needs the package yourdfpy: {install_hint(EXTRA, 'yourdfpy')}") from None
    data, lines = _xml(path, options)
    try:  # yourdfpy would read a file that is not well-formed XML in lxml's recovery mode
        root = etree.fromstring(data)
    except etree.XMLSyntaxError as e:
        line, col = e.position if lines else (0, 0)
        raise UrdfError(path, f"not well-formed XML: {_entity_message(e.msg, data)}", line, col) from None
    if root.tag != "robot":
        raise UrdfError(
            path, f"the top element is <{root.tag}>, not <robot>", root.sourceline if lines else 0
        )
    elements = _check_joints(path, root, lines)
    try:
        model = yourdfpy.URDF.load(
            io.BytesIO(data),
            build_scene_graph=False,
            load_meshes=False,
            build_collision_scene_graph=False,
            load_collision_meshes=False,
            filename_handler=yourdfpy.filename_handler_null,
        )
    except Exception as e:  # yourdfpy raises what its parsing meets (KeyError, ValueError, ...)
        raise UrdfError(path, f"cannot be read as URDF: {type(e).__name__}: {e}") from None
    return model, elements, lines


def _entity_message(message: str, data: bytes) -> str:
    """lxml's message, or for an entity the file declares as external (``SYSTEM`` or ``PUBLIC``,
    which lxml calls "not defined"), that such entities are not expanded."""
    import re

    m = re.match(r"Entity '([^']+)' not defined", message)
    if m is None:
        return message
    name = re.escape(m.group(1).encode())
    if re.search(rb"<!ENTITY\s+(?:%\s+)?" + name + rb"\s+(?:SYSTEM|PUBLIC)\b", data):
        return (
            f"the entity &{m.group(1)}; is external (SYSTEM or PUBLIC): entities that name other files are not "
            "expanded, a URDF file is read alone; write its text in place"
        )
    return message


def _walk(path: Path, model: Any, base: str, tip: str, through: str | None = None) -> list[tuple[Any, bool]]:
    """The yourdfpy joints from ``base`` to ``tip``, each with whether it is walked up (from its
    child to its parent, so inverted) rather than down.

    The path between two links of a tree is unique: up from ``base`` to the lowest link both hang
    from, then down to ``tip``. When it goes both up and down (``base`` and ``tip`` on different
    branches), ``through`` must name the link where it turns, so that a wrong link name does not
    read a limb through a torso silently; when given, it must be that link in any case.
    """
    for name in (base, tip) + ((through,) if through is not None else ()):
        if name not in model.link_map:
            close = difflib.get_close_matches(name, list(model.link_map), n=1, cutoff=0.6)
            guess = f"; did you mean {close[0]!r}?" if close else ""
            every = ", ".join(model.link_map) or "none"  # all of them: the one meant may be any
            what = "through: link" if name == through and name not in (base, tip) else "link"
            raise UrdfError(path, f"{what} {name!r} is not in the file{guess} (links: {every})")
    above: dict[str, list[Any]] = {}
    for j in model.robot.joints:
        above.setdefault(j.child, []).append(j)

    def up(link: str) -> tuple[list[Any], list[str]]:  # the joints from link up to the root, nearest first, and the links
        joints: list[Any] = []
        links = [link]
        while link in above:
            if len(above[link]) > 1:
                names = _some(j.name for j in above[link])
                raise UrdfError(
                    path, f"link {link!r} is the child of several joints ({names}): a URDF is a tree"
                )
            joints.append(above[link][0])
            link = joints[-1].parent
            if link in links:
                raise UrdfError(path, f"the joints above link {link!r} form a loop: a URDF is a tree")
            links.append(link)
        return joints, links

    from_base, base_links = up(base)
    from_tip, tip_links = up(tip)
    at_tip = {link: k for k, link in enumerate(tip_links)}
    turn = next((link for link in base_links if link in at_tip), None)
    if turn is None:
        def top(links: list[str]) -> str:
            return f"{links[0]!r} is a root" if len(links) == 1 else f"{links[0]!r} hangs from the root {links[-1]!r}"

        raise UrdfError(
            path,
            f"no chain of joints leads from link {base!r} to link {tip!r}: they are in different trees "
            f"({top(base_links)}, {top(tip_links)})",
        )
    ups = from_base[: base_links.index(turn)]
    downs = from_tip[: at_tip[turn]][::-1]
    if ups and downs and through is None:
        raise UrdfError(
            path,
            f"no chain of joints leads down from link {base!r} to link {tip!r}: they hang from link {turn!r} on "
            f"different branches; write `through: {turn}` to read the limb up from {base!r} to {turn!r} and down "
            f"to {tip!r}",
        )
    if through is not None and through != turn:
        raise UrdfError(
            path,
            f"through: the chain from link {base!r} to link {tip!r} turns at link {turn!r}, not at {through!r}",
        )
    return [(j, True) for j in ups] + [(j, False) for j in downs]


def read_chain(
    path: Path,
    base_link: str,
    tip_link: str,
    *,
    q: Mapping[str, float] | None = None,
    passive: Iterable[str] = (),
    prefix: str = "",
    angle_scale: float = 1.0,
    xacro: XacroOptions | None = None,
    through: str | None = None,
) -> UrdfChain:
    """The joints of a URDF file from ``base_link`` to ``tip_link`` (fixed ones too), in the file's units.

    Parameters
    ----------
    path : the URDF file (``.xacro``: expanded by xacro first).
    base_link, tip_link : the links at the two ends of the chain (equal: an empty chain).
    q : joint values by URDF name in the mechanism file's units (angles times ``angle_scale`` are
        radians); joints left out are at 0. Fixed and mimic joints take none.
    passive : URDF names of moving joints that are passive (the others are actuated; a mimic
        joint is neither).
    prefix : put in front of each joint's name and of the leader named by ``mimic``.
    angle_scale : radians per angle unit of the mechanism file: URDF's radians (``rpy``, revolute
        limits and mimic offsets) are divided by it; ``theta`` is ``q``'s value as it is.
    xacro : what a ``.xacro`` file may read beyond its own directory tree (default: nothing).
    through : the link where a chain that goes up from ``base_link`` and then down to
        ``tip_link`` turns (their lowest common ancestor); needed for such a chain only.

    A joint walked up, from its child link to its parent (``tip_link`` above ``base_link``, or
    the part of a chain up to ``through``), is inverted: a joint of the same name and value at
    the child's origin, its axis negated (the URDF's value keeps its meaning: the child turned by
    ``+v`` about the axis relative to the parent), then a fixed joint ``NAME.inverse_origin``
    whose origin is the inverse of the URDF's, its child the parent link.

    Raises
    ------
    UrdfError : the file cannot be read, a link is missing, no chain joins them, a joint on it
        cannot be part of a limb, or ``q`` or ``passive`` name a joint that takes no value.
    """
    path = Path(path)
    model, elements, lines = _load(path, xacro)
    walked = _walk(path, model, base_link, tip_link, through)
    chain = [j for j, _ in walked]

    def fault(j: Any, message: str) -> UrdfError:
        return UrdfError(
            path, f"<joint name={j.name!r}>: {message}", elements[j.name].sourceline if lines else 0
        )

    leaders: list[Any] = []
    for j in chain:
        if KINDS.get(j.type) is None:
            what = f"type {j.type!r} cannot be a joint of a limb" if j.type else "has no type"
            raise fault(j, f"{what} (revolute, continuous, prismatic or fixed only)")
        if j.type != "fixed" and not np.linalg.norm(j.axis):
            raise fault(j, "<axis xyz>: is zero, not a direction")
        leader = None if j.mimic is None else model.joint_map.get(j.mimic.joint)
        if j.mimic is not None and (leader is None or leader.mimic is not None or leader.type not in MOVING):
            why = "is not a joint of the file" if leader is None else f"is a {leader.type} joint"
            why = _mimic_leader(model, j, leader) if leader and leader.mimic else why
            raise fault(j, f"<mimic joint>: {j.mimic.joint!r} {why}")
        leaders.append(leader)
    valued = [j.name for j in chain if j.type != "fixed" and j.mimic is None]
    by_name = {j.name: j for j in chain}
    q, passive = dict(q or {}), list(passive)
    for key, given in (("q", q), ("passive", passive)):
        for name in given:
            if name not in valued:
                other = by_name.get(name)
                why = "is not a joint of the chain" if other is None else "is fixed"
                why = f"mimics {other.mimic.joint!r}" if other and other.mimic else why
                moving = f"the chain's moving joints: {_some(valued)}"
                raise UrdfError(path, f"{key}: joint {name!r} {why} ({moving})")
    for name, value in q.items():
        if not isinstance(value, numbers.Real) or isinstance(value, bool) or not math.isfinite(value):
            raise UrdfError(path, f"q: joint {name!r}: {value!r} is not a finite number")
    joints: list[dict[str, Any]] = []
    for (j, inverted), leader in zip(walked, leaders, strict=True):
        joint = _joint(j, leader, prefix, angle_scale, q.get(j.name, 0.0), j.name not in passive)
        if inverted:
            taken = f"{j.name}{INVERSE_ORIGIN}"
            if taken in model.joint_map:
                raise fault(j, f"cannot be walked up: the name {taken!r} of its inverted origin is a joint of the file")
            joints += _inverted(joint, j.parent, angle_scale)
        else:
            joints.append(joint)
    links = [base_link] + [j.get("child") for j in joints]
    return UrdfChain(path, base_link, tip_link, joints, links)


INVERSE_ORIGIN = ".inverse_origin"
"""The end of the name of the fixed joint that follows a joint walked up (:func:`read_chain`)."""


def _inverted(joint: dict[str, Any], parent: str, angle_scale: float) -> list[dict[str, Any]]:
    """A joint of the ``convention: urdf`` form (:func:`_joint`) walked from its child to its
    ``parent``: ``T_child_parent = M(v)^-1 O^-1 = M_{-axis}(v) O^-1``, a moving joint at the
    child's origin (its axis negated, nothing else changed) then a fixed joint (origin ``O^-1``).
    A fixed joint is the fixed one alone."""
    from .kinematics import origin_transform

    o = joint["origin"]
    T = np.linalg.inv(origin_transform(o["xyz"], o["rpy"], angle_scale))
    back = {
        "name": joint["name"] + INVERSE_ORIGIN,
        "type": "fixed",
        "origin": {
            "xyz": [_number(x) for x in T[:3, 3]],
            "rpy": [_number(a / angle_scale) for a in rpy_from_matrix(T[:3, :3])],
        },
        "child": parent,
    }
    if joint["type"] == "fixed":
        return [{**back, "name": joint["name"]}]
    moving = {k: v for k, v in joint.items() if k != "child"}
    moving["origin"] = {"xyz": [0.0, 0.0, 0.0], "rpy": [0.0, 0.0, 0.0]}
    moving["axis"] = [_number(-a) for a in joint["axis"]]
    return [moving, back]


def mimic_cycle(start: str, leader_of: Mapping[str, str]) -> list[str] | None:
    """The cycle of mimic joints that following ``leader_of`` from ``start`` runs into, as
    ``[a, b, ..., a]`` (None: the chain of leaders ends)."""
    seen = [start]
    name = leader_of.get(start)
    while name is not None and name not in seen and len(seen) < 100_000:
        seen.append(name)
        name = leader_of.get(name)
    if name is None or name not in seen:
        return None
    return [*seen[seen.index(name) :], name]


def _mimic_leader(model: Any, j: Any, leader: Any) -> str:
    """Why ``j`` cannot mimic ``leader``, a mimic joint itself: the cycle they are in, if any."""
    leader_of = {k.name: k.mimic.joint for k in model.robot.joints if k.mimic is not None}
    cycle = mimic_cycle(j.name, leader_of)
    if cycle is None:
        return f"mimics {leader.mimic.joint!r} itself"
    return (
        f"mimics {leader.mimic.joint!r}: the mimic joints form a cycle ({' -> '.join(cycle)}), "
        "none of them moves on its own"
    )


def _joint(
    j: Any, leader: Any, prefix: str, angle_scale: float, value: float, actuated: bool
) -> dict[str, Any]:
    """One yourdfpy joint (mimicking ``leader``, or None) in the ``convention: urdf`` form; see :func:`read_chain`."""
    kind = KINDS[j.type]
    scale = angle_scale if kind == "revolute" else 1.0  # of this joint's values: radians or lengths
    T = np.eye(4) if j.origin is None else np.asarray(j.origin, dtype=float)
    out: dict[str, Any] = {"name": prefix + j.name, "type": kind}
    if kind != "fixed" and j.mimic is None:
        out["actuated"] = actuated
    out["origin"] = {
        "xyz": [_number(x) for x in T[:3, 3]],
        "rpy": [_number(a / angle_scale) for a in rpy_from_matrix(T[:3, :3])],
    }
    if kind != "fixed":
        axis = np.asarray(j.axis, dtype=float)
        out["axis"] = [_number(a) for a in axis / np.linalg.norm(axis)]
        if j.mimic is None:
            out["theta" if kind == "revolute" else "d"] = _number(value)
    out["child"] = j.child
    if j.mimic is not None:
        leader_scale = angle_scale if KINDS[leader.type] == "revolute" else 1.0
        out["mimic"] = {
            "joint": prefix + j.mimic.joint,
            "multiplier": _number(j.mimic.multiplier * leader_scale / scale),
            "offset": _number(j.mimic.offset / scale),
        }
    limit = j.limit
    if limit is not None and kind != "fixed":
        if j.type != "continuous" and (limit.lower is not None or limit.upper is not None):
            out["position_limit"] = [_number((b or 0.0) / scale) for b in (limit.lower, limit.upper)]
        if limit.velocity is not None and limit.velocity > 0:
            out["velocity_limit"] = _number(limit.velocity / scale)
        if limit.effort is not None and limit.effort > 0:
            out["torque_limit"] = _number(limit.effort)
    return out


def _scalar(x: Any) -> str:
    """One value in YAML flow style that ``yaml.safe_load`` reads back as it is."""
    import yaml

    if isinstance(x, bool):
        return "true" if x else "false"
    if isinstance(x, float):
        text = repr(x)  # YAML 1.1 wants a point in the mantissa: 1e-05 would read as a string
        mantissa, e, exponent = text.partition("e")
        return f"{mantissa}.0e{exponent}" if e and "." not in mantissa else text
    if isinstance(x, list):
        return "[" + ", ".join(_scalar(v) for v in x) + "]"
    if isinstance(x, dict):
        return "{" + ", ".join(f"{_scalar(k)}: {_scalar(v)}" for k, v in x.items()) + "}"
    plain = x[:1].isalpha() and all(c.isalnum() or c in "_-./" for c in x)
    if plain and yaml.safe_load(x) == x:
        return x
    return yaml.safe_dump(x, default_style='"', width=math.inf, allow_unicode=True).rstrip("\n")


def limb_yaml(chain: UrdfChain, *, limb_name: str, angle_unit: str = "rad") -> str:
    """The chain as a limb in the ``convention: urdf`` form, the YAML to paste under ``limbs:``.

    One joint a line in flow style, numbers in their shortest round-trip form; a comment at the
    top names the URDF file, the two links and the unit of the angles. ``yaml.safe_load`` of it
    gives ``[{"name": limb_name, "convention": "urdf", "joints": chain.joints}]``.
    """
    source = str(chain.file).replace("\n", " ")
    lines = [
        f"# {source}: link {chain.base_link!r} to link {chain.tip_link!r} (angles in {angle_unit})",
        f"- name: {_scalar(limb_name)}",
        "  convention: urdf",
        "  joints:" + ("" if chain.joints else " []"),
    ]
    lines += [f"    - {_scalar(joint)}" for joint in chain.joints]
    return "\n".join(lines) + "\n"
