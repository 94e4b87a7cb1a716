"""User component files: a netlist's ``plugins:`` (and diagnose's candidate files) imported
once per real path, each as its own module; a failure names the plugin file and line."""
from __future__ import annotations

import hashlib
import importlib.util
import os
import re
import sys
import traceback
from pathlib import Path
from types import ModuleType

from hydrospice.ports.errors import NetlistError

from .circuit import Mark
from .yamlmarks import one_line

__all__ = ["PLUGINS", "import_plugin"]

#: real path of a plugin file -> its module (each file is imported once per process)
PLUGINS: dict[str, ModuleType] = {}


def import_plugin(path: Path, display: str, mark: Mark) -> ModuleType:
    """Import the Python file ``path`` (named ``display`` in messages, at ``mark``)."""
    key = os.path.realpath(path)
    if key in PLUGINS:
        return PLUGINS[key]
    if not path.exists():
        raise mark.error(NetlistError, f"plugin file not found: {display}", item="plugins")
    if not path.is_file():
        raise mark.error(NetlistError, f"plugin {display} is not a file", item="plugins")
    stem = re.sub(r"\W", "_", path.stem) or "plugin"
    modname = f"hydrospice_plugin_{hashlib.sha1(key.encode()).hexdigest()[:12]}_{stem}"
    spec = importlib.util.spec_from_file_location(modname, key)
    if spec is None or spec.loader is None:
        raise mark.error(NetlistError, f"plugin {display} is not an importable Python file",
                         item="plugins")
    module = importlib.util.module_from_spec(spec)
    sys.modules[modname] = module
    try:
        spec.loader.exec_module(module)
    except (Exception, SystemExit) as e:
        sys.modules.pop(modname, None)
        raise mark.error(NetlistError, f"importing plugin {display} failed"
                                       f"{_failure(e, key, display)}", item="plugins") from None
    PLUGINS[key] = module
    return module


def _failure(e: BaseException, key: str, display: str) -> str:
    """`` at FILE:LINE: what`` of an exception raised while a plugin was imported."""
    where = ""
    if isinstance(e, SyntaxError) and e.lineno:
        where = f" at {display}:{e.lineno}"
        msg = f"SyntaxError: {e.msg}"
    else:
        msg = f"{type(e).__name__}: {one_line(e)}"
        frames = [f for f in traceback.extract_tb(e.__traceback__)
                  if os.path.realpath(f.filename) == key]
        if frames:
            where = f" at {display}:{frames[-1].lineno}"
    return f"{where}: {msg}"
