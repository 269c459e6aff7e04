"""Command-line options that several commands share, declared once."""


def add_set_option(parser, example: str = "vehicle.wheelset.mass=900", note: str = "") -> None:
    """``--set PATH=VALUE`` (repeatable) into ``args.overrides``: one model value by its dotted path."""
    parser.add_argument("--set", dest="overrides", action="append", default=[], metavar="PATH=VALUE",
                        help=f"override one model value (repeatable), dotted path as in the model files, SI units, "
                             f"e.g. {example}" + (f" ({note})" if note else ""))


def add_spring_option(parser) -> None:
    """``--spring NAME|FILE`` into ``args.spring``: the vehicle's spring set from a spring-set file."""
    parser.add_argument("--spring", default=None, metavar="NAME|FILE",
                        help="spring set under models/springs/ or a TOML file of primary_set.toml's shape (the "
                             "drawings: wire_diameter, coil_diameter, active_coils, total_coils, free_length, ...) "
                             "in place of the one the vehicle file names; the chains are derived from its drawings")


def add_assembly_option(parser, scope: str = "") -> None:
    """``--assembly matrix|reference`` into ``args.assembly``: how the ride hands its connectors to Exudyn."""
    from metro_exudyn.api.settings import RideSettings
    parser.add_argument("--assembly", default=None, metavar="{matrix,reference}",
                        help=f"{scope}matrix: the linear connectors and the weights as one constant sparse matrix "
                             "object; reference: every connector and weight its own Exudyn item; the same model "
                             f"(histories within 3e-8; docs/performance.md) (default {RideSettings.assembly})")


def add_record_options(parser, map_help: str = "channel map (TOML)", sections_help: str = "track sections (TOML)") -> None:
    """A measured record and what describes it: ``record``, ``--map``, ``--sections``, ``--track``."""
    parser.add_argument("record", metavar="FILE", help="measured record: .csv, .mat, .mf4/.mdf or .tdms")
    parser.add_argument("--map", required=True, metavar="MAP", help=map_help)
    parser.add_argument("--sections", metavar="SECTIONS", help=sections_help)
    parser.add_argument("--track", default="slab60", help="track model of a record without --sections (default slab60)")


def default_out_dir(command: str, args, names):
    """out/<command>-<hash>: the hash of the named arguments (a file's bytes where an argument
    names files) and the package version, so the same inputs write the same files there."""
    import hashlib
    from pathlib import Path

    from metro_exudyn.model import version as package_version
    h = hashlib.sha256(f"{command}|{package_version.__version__}".encode())
    for name in names:
        value = getattr(args, name)
        for v in value if isinstance(value, (list, tuple)) else [value]:
            p = Path(str(v))
            h.update(f"|{name}=".encode() + (p.read_bytes() if v is not None and p.is_file() else str(v).encode()))
    return Path("out") / f"{command}-{h.hexdigest()[:10]}"
