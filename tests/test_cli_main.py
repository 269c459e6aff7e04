"""The command line loads a command (and Exudyn behind it) only when that command is run."""
from __future__ import annotations

import json
import subprocess
import sys

from metro_exudyn.cli.main import COMMANDS

_PROBE = """
import json, sys
from metro_exudyn.cli.main import main
try:
    main({argv!r})
except SystemExit:
    pass
heavy = sorted(m for m in sys.modules if m == "exudyn" or m.startswith(("exudyn.", "metro_exudyn.cli.commands.")))
print(json.dumps(heavy), file=sys.stderr)
"""


def _imported_after(argv: list[str]) -> tuple[str, list[str]]:
    """Run ``main(argv)`` in a fresh interpreter; its stdout and the Exudyn / command modules it loaded."""
    done = subprocess.run([sys.executable, "-c", _PROBE.format(argv=argv)], capture_output=True, text=True,
                          timeout=120, check=True)
    return done.stdout, json.loads(done.stderr.strip().splitlines()[-1])


def test_version_does_not_import_exudyn_or_any_command():
    out, heavy = _imported_after(["--version"])
    assert out.startswith("metro-exudyn ")
    assert heavy == []


def test_help_lists_every_command_without_importing_them():
    out, heavy = _imported_after(["--help"])
    for name in COMMANDS:
        assert f"    {name} " in out, name
    assert heavy == []


def test_a_command_imports_only_itself_and_keeps_its_options():
    out, heavy = _imported_after(["track", "--help"])
    assert "--json" in out and "--out DIR" in out and "--force" in out
    commands = [m for m in heavy if m.startswith("metro_exudyn.cli.commands.")]
    assert commands == ["metro_exudyn.cli.commands.track"]
