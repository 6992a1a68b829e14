"""Finding opmode classes in a Python file: ``robotlib run FILE.py[:ClassName]``."""

from __future__ import annotations

import hashlib
import importlib.util
import inspect
import sys
from pathlib import Path

from robotlib.errors import OpModeError
from robotlib.opmode.command_opmode import CommandOpMode
from robotlib.opmode.linear import LinearOpMode
from robotlib.opmode.opmode import OpMode

_BASE_CLASSES = (OpMode, LinearOpMode, CommandOpMode)


def split_spec(spec: str) -> tuple[Path, str | None]:
    """``"dir/file.py:Name"`` -> ``(Path("dir/file.py"), "Name")``; the name is optional."""
    path, sep, name = spec.rpartition(":")
    if not sep or not path.endswith(".py"):
        return Path(spec), None
    return Path(path), name or None


def load_module(path: Path):
    """Import a Python file as a module of its own (its folder is importable while it loads)."""
    if not path.is_file():
        raise OpModeError(f"{path}: no such file")
    digest = hashlib.sha1(str(path.resolve()).encode()).hexdigest()[:8]
    module_name = f"robotlib_opmode_{path.stem}_{digest}"
    spec = importlib.util.spec_from_file_location(module_name, path)
    if spec is None or spec.loader is None:
        raise OpModeError(f"{path}: cannot be imported as Python")
    module = importlib.util.module_from_spec(spec)
    folder = str(path.resolve().parent)
    sys.path.insert(0, folder)
    sys.modules[module_name] = module
    try:
        spec.loader.exec_module(module)
    except Exception as error:
        sys.modules.pop(module_name, None)
        raise OpModeError(f"{path}: importing it raised {type(error).__name__}: {error}") from error
    except BaseException:
        sys.modules.pop(module_name, None)
        raise
    finally:
        sys.path.remove(folder)
    return module


def find_opmodes(path: str | Path) -> list[type[OpMode]]:
    """The opmode classes defined in a file, in the order they appear."""
    module = load_module(Path(path))
    found = [
        value
        for value in vars(module).values()
        if inspect.isclass(value)
        and issubclass(value, OpMode)
        and value not in _BASE_CLASSES
        and value.__module__ == module.__name__
    ]
    return found  # a module's namespace keeps definition order


def load_opmode_class(spec: str) -> type[OpMode]:
    """The opmode class named by ``FILE.py[:ClassName]``.

    Without a class name the file must define exactly one opmode; otherwise the error lists them.
    """
    path, name = split_spec(spec)
    found = find_opmodes(path)
    names = ", ".join(cls.__name__ for cls in found) or "(none)"
    if name is not None:
        for cls in found:
            if cls.__name__ == name:
                return cls
        raise OpModeError(f"{path}: no opmode class {name!r}; opmodes found: {names}")
    if len(found) != 1:
        problem = "defines no opmode class" if not found else "defines several opmodes"
        raise OpModeError(f"{path}: {problem}; choose one with {path}:ClassName (found: {names})")
    return found[0]


def create_opmode(cls: type[OpMode]) -> OpMode:
    """An instance of ``cls``; an exception from its constructor is an ``OpModeError``."""
    try:
        return cls()
    except Exception as error:
        raise OpModeError(f"{cls.__name__}() raised {type(error).__name__}: {error}") from error


def opmode_kind(cls: type[OpMode]) -> str:
    """``"command"``, ``"linear"`` or ``"iterative"``."""
    if issubclass(cls, CommandOpMode):
        return "command"
    if issubclass(cls, LinearOpMode):
        return "linear"
    return "iterative"
