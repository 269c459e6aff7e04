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


# cli/commands/track.py imports output.track_files._write; that file belongs to another branch's work
# (left for the integrator), so it is named here rather than silently passed.
_PRIVATE_IMPORTS_ELSEWHERE = {("track", "_write")}


def test_commands_import_no_private_library_names():
    """The command line uses the library's public names only (a private name is free to change)."""
    import ast
    from pathlib import Path

    import metro_exudyn.cli.commands as commands
    found = set()
    for path in Path(commands.__file__).parent.glob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and (node.module or "").startswith("metro_exudyn.") \
                    and not node.module.startswith("metro_exudyn.cli"):
                found |= {(path.stem, a.name) for a in node.names if a.name.startswith("_")}
    assert found == _PRIVATE_IMPORTS_ELSEWHERE


def test_stress_case_title_names_track_roughness_speed_seed_and_length():
    import numpy as np

    from metro_exudyn.analysis.ride_stress import RideStress
    from metro_exudyn.output.headers import stress_case_title
    rs = RideStress(fs_Hz=1000.0, speed_m_per_s=25.0, locations={(1, "inner", "bottom"): np.zeros(4000)},
                    segments={}, segment_coils_from_bottom={}, static_Pa={}, total_coils={}, active_coils={},
                    case={"track": "slab60", "roughness": "aar5", "seed": 3})
    assert stress_case_title(rs) == "slab60, aar5, 90 km/h, seed 3, 4.0 s analysed (0.10 km)"


def test_the_command_line_contract_forbids_every_library_package_but_api_model_and_output():
    """pyproject's import-linter contract (checked by `make test`) names every other package of
    metro_exudyn, so a package added later is forbidden to the command line until the API offers it."""
    from pathlib import Path

    import tomllib

    import metro_exudyn
    root = Path(metro_exudyn.__file__).parent
    config = tomllib.loads((root.parents[1] / "pyproject.toml").read_text())
    contract, = [c for c in config["tool"]["importlinter"]["contracts"] if c.get("source_modules") == ["metro_exudyn.cli"]]
    packages = {f"metro_exudyn.{p.name}" for p in root.iterdir() if (p / "__init__.py").is_file()}
    allowed = {"metro_exudyn.cli", "metro_exudyn.api", "metro_exudyn.model", "metro_exudyn.output"}
    assert contract["type"] == "forbidden"
    assert set(contract["forbidden_modules"]) == packages - allowed | {"exudyn"}


def test_one_api_module_loads_no_other_part_of_the_api():
    """A command imports the API module it needs; the API package itself loads its result modules
    (and the studies and SciPy behind them) only when one is used, so light commands stay light."""
    code = ("import json, sys, metro_exudyn.api.settings; "
            "print(json.dumps(sorted(m for m in sys.modules if m.startswith('metro_exudyn.api'))))")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120, check=True)
    assert json.loads(done.stdout) == ["metro_exudyn.api", "metro_exudyn.api.settings"]
