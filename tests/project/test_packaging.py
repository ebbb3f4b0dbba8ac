"""The built wheel is complete: it ships the grammar as package data and every subpackage,
installs into a fresh virtual environment outside the checkout, and ``eant check`` runs
there without the source tree.

The fresh environment gets the wheel *with its dependencies*, resolved by pip from the
declared requirements (its cache and the package index), exactly as a user's ``pip install``
would: nothing is borrowed from the test environment, so a dependency missing from
pyproject.toml fails here (lark's strict mode needs interegular).  It takes 20 to
60 s, so it is in the slow suite; ``.ci/run`` runs the README's plain install (no extras)
with the everyday commands in it on every run.
"""

import importlib.util
import os
import shutil
import subprocess
import sys
import venv
import zipfile
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
SOURCES = ("pyproject.toml", "README.md", "LICENSE", "eantlang", "grammar")


def _can_build_offline() -> bool:
    """Whether this environment has what pyproject.toml's build-system requires."""
    try:
        setuptools = version("setuptools")
    except PackageNotFoundError:
        return False
    major, minor = (int(x) for x in setuptools.split(".")[:2])
    if (major, minor) < (68, 0):
        return False
    # setuptools >= 70.1 writes wheels itself; older ones need the wheel package.
    return (major, minor) >= (70, 1) or importlib.util.find_spec("wheel") is not None


def sh(*argv, cwd, env=None, timeout=300):
    result = subprocess.run(
        [str(a) for a in argv], capture_output=True, text=True, cwd=cwd, env=env, timeout=timeout
    )
    return result


@pytest.fixture(scope="module")
def wheel(tmp_path_factory):
    """Build the wheel from a copy of the sources (the checkout is shared: no build/ in it)."""
    if shutil.which("git") is None and not (ROOT / "pyproject.toml").exists():
        pytest.skip("no source tree")
    src = tmp_path_factory.mktemp("src")
    for name in SOURCES:
        path = ROOT / name
        if path.is_dir():
            shutil.copytree(path, src / name, ignore=shutil.ignore_patterns("__pycache__"))
        else:
            shutil.copy2(path, src / name)
    out = tmp_path_factory.mktemp("dist")
    # Offline with this environment's setuptools when it can build the project; otherwise
    # pip fetches the build requirements of pyproject.toml into an isolated environment.
    offline = ["--no-build-isolation", "--no-index"] if _can_build_offline() else []
    result = sh(
        sys.executable, "-m", "pip", "wheel", "--no-deps", *offline, "-q", "-w", out, src, cwd=src
    )
    assert result.returncode == 0, result.stderr[-2000:]
    (built,) = out.glob("eantlang-*.whl")
    return built


def test_wheel_ships_the_grammar_and_every_subpackage(wheel):
    names = set(zipfile.ZipFile(wheel).namelist())
    assert "eantlang/grammar/eant.lark" in names
    assert "eantlang/cli/check.py" in names
    assert {"eantlang/py.typed", "eantlang/__main__.py"} <= names
    assert any(n.endswith(".dist-info/licenses/LICENSE") or n.endswith("/LICENSE") for n in names)
    source_packages = {
        p.parent.relative_to(ROOT).as_posix()
        for p in (ROOT / "eantlang").rglob("__init__.py")
        if "__pycache__" not in p.parts
    }
    shipped = {n.rsplit("/", 1)[0] for n in names if n.endswith("/__init__.py")}
    assert source_packages - shipped == set(), "subpackages missing from the wheel"
    entry_points = next(n for n in names if n.endswith(".dist-info/entry_points.txt"))
    text = zipfile.ZipFile(wheel).read(entry_points).decode()
    assert "eant = eantlang.cli:run" in text


@pytest.mark.slow  # 20-60 s of pip; .ci/run's plain install covers the dependencies on every run
def test_installed_wheel_runs_eant_check_outside_the_checkout(wheel, tmp_path):
    env_dir = tmp_path / "venv"
    venv.create(env_dir, with_pip=False, clear=True)
    bindir = env_dir / ("Scripts" if os.name == "nt" else "bin")
    python = bindir / ("python.exe" if os.name == "nt" else "python")
    # The wheel and its declared dependencies, nothing else (no extras).
    result = sh(
        sys.executable,
        "-m",
        "pip",
        "--python",
        python,
        "install",
        "-q",
        wheel,
        cwd=tmp_path,
        timeout=900,
    )
    assert result.returncode == 0, result.stderr[-2000:]

    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME")}
    work = tmp_path / "elsewhere"
    work.mkdir()
    shutil.copy2(ROOT / "examples" / "fig5.eant", work / "fig5.eant")
    (work / "bad.eant").write_text("genome b {\n  N0/2 Ix\n}\n")

    where = sh(python, "-c", "import eantlang; print(eantlang.__file__)", cwd=work, env=env)
    assert where.returncode == 0, where.stderr
    assert Path(where.stdout.strip()).is_relative_to(env_dir)

    eant = bindir / "eant"
    ok = sh(eant, "check", "fig5.eant", cwd=work, env=env)
    assert (ok.returncode, ok.stderr) == (0, ""), ok.stderr
    bad = sh(eant, "check", "bad.eant", cwd=work, env=env)
    assert bad.returncode == 1
    assert bad.stderr == (
        "bad.eant:2:3: error[incomplete]: the genome ends before neuron N0 has all its inputs "
        "(1 of 2)\n"
    )
    version = sh(eant, "--version", cwd=work, env=env)
    assert version.returncode == 0 and version.stdout.startswith("eant ")
    for argv in (
        ("fmt", "--check", "fig5.eant"),
        ("eval", "fig5.eant", "--inputs", "[[1, 2]]"),
        ("draw", "fig5.eant", "--dot"),
        ("mutate", "fig5.eant", "--seed", "1"),
    ):
        r = sh(eant, *argv, cwd=work, env=env)
        assert r.returncode == 0, (argv, r.stderr)
    # Nothing but the wheel's own requirements is installed: no test tools.
    missing = sh(python, "-c", "import pytest", cwd=work, env=env)
    assert missing.returncode != 0
