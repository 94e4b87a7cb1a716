"""The repository folders install as the namespace package ``hydrospice`` (no root
``__init__``), both editable (how CI installs) and as a regular wheel."""
import os
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
SUBPACKAGES = ["ports", "components", "library", "solver", "cli", "netlists", "analysis", "calibration"]


def test_editable_import_maps_folders():
    import hydrospice.components
    import hydrospice.ports
    import hydrospice.solver
    assert Path(hydrospice.ports.__file__).parent == ROOT / "ports"
    assert Path(hydrospice.solver.__file__).parent == ROOT / "solver"
    import hydrospice
    assert getattr(hydrospice, "__file__", None) is None      # a namespace package


@pytest.mark.skipif(os.environ.get("HYDROSPICE_SKIP_WHEEL") == "1", reason="wheel test disabled")
def test_regular_wheel_install(tmp_path):
    wheel_dir = tmp_path / "wheel"
    subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation",
                    "-q", "-w", str(wheel_dir), str(ROOT)], check=True, cwd=tmp_path)
    (whl,) = wheel_dir.glob("hydrospice-*.whl")
    names = zipfile.ZipFile(whl).namelist()
    assert "hydrospice/__init__.py" not in names
    for sub in SUBPACKAGES:
        assert f"hydrospice/{sub}/__init__.py" in names, sub
    assert any(n.startswith("hydrospice/netlists/") and n.endswith(".yaml") for n in names) or \
        not list((ROOT / "netlists").glob("*.yaml"))
    target = tmp_path / "site"
    subprocess.run([sys.executable, "-m", "pip", "install", "--no-deps", "-q", "--target",
                    str(target), str(whl)], check=True)
    code = ("import hydrospice.solver, hydrospice.library, hydrospice.ports as p; "
            "print(p.__file__)")
    env = dict(os.environ, PYTHONPATH=str(target))
    out = subprocess.run([sys.executable, "-I", "-c",
                          f"import sys; sys.path.insert(0, {str(target)!r}); {code}"],
                         check=True, capture_output=True, text=True, cwd=tmp_path, env=env)
    assert out.stdout.strip().startswith(str(target))
