"""Every command works on the plain install, and a failure of the
installation itself (lark without interegular) is reported as what it is — a configuration
error, exit 2 — never as a syntax error at 1:1 of the user's file."""

import os
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

from eantlang.cli import main
from eantlang.language.parser import lark_parser

ROOT = Path(__file__).resolve().parents[2]
FIG5 = str(ROOT / "examples" / "fig5.eant")

# interegular made unimportable, as on an installation without it.
WITHOUT_INTEREGULAR = "import sys; sys.modules['interegular'] = None; "


def test_core_dependencies_carry_what_strict_mode_needs():
    meta = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))
    deps = meta["project"]["dependencies"]
    assert any(d.startswith("lark[interegular]") for d in deps), deps


def test_the_parser_is_built_strict():
    # strict=True: the grammar's terminals are checked for collisions every time it is built.
    assert lark_parser().options.strict is True


@pytest.mark.parametrize(
    "argv",
    [["check", FIG5], ["fmt", FIG5], ["eval", FIG5, "--inputs", "[[1, 2]]"]],
)
def test_a_missing_dependency_is_a_configuration_error_exit_2(argv):
    code = WITHOUT_INTEREGULAR + f"from eantlang.cli import main; sys.exit(main({argv!r}))"
    env = {k: v for k, v in os.environ.items() if k != "EANT_DEBUG"}
    r = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=120
    )
    assert r.returncode == 2, r.stderr
    assert r.stderr.startswith(f"eant {argv[0]}: configuration error: cannot build the genome")
    assert "interegular" in r.stderr and "error[syntax]" not in r.stderr
    assert len(r.stderr.splitlines()) == 1 and "Traceback" not in r.stderr


def test_an_internal_error_is_exit_2_and_one_line(capsys, monkeypatch):
    import eantlang.cli.check as check

    def boom(*_args):
        raise RuntimeError("unexpected")

    monkeypatch.delenv("EANT_DEBUG", raising=False)
    monkeypatch.setattr(check, "_check", boom)
    assert main(["check", FIG5]) == 2
    err = capsys.readouterr().err
    assert err.startswith("eant check: internal error: RuntimeError: unexpected")
    assert len(err.splitlines()) == 1
