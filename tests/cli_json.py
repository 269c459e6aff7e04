"""``metro-exudyn ARGV --json`` in the test's own process, for tests that read a command's summary."""
import contextlib
import io
import json

from metro_exudyn.cli.main import main


def run_json(*argv: str) -> dict:
    """The parsed ``--json`` summary of ``metro-exudyn ARGV`` (exit code 0 asserted)."""
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        code = main([*argv, "--json"])
    assert code == 0, argv
    return json.loads(out.getvalue())
