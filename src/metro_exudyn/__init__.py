"""metro-exudyn: time-domain vehicle-track dynamics of metro primary-suspension coil springs.

The public API (:mod:`metro_exudyn.api`) is loaded on first use, so that ``import metro_exudyn``
and the command line stay cheap::

    import metro_exudyn as mx
    run = mx.ride(track="slab60", roughness="aar5", speed_kmh=90, duration_s=6)
"""
from metro_exudyn.model.version import __version__

_API = ("ride", "frequency", "compare", "fatigue", "spring", "sweep", "assess", "uncertainty", "load_vehicle",
        "load_track", "load_spring_set", "load_roughness", "load_sn_curve", "RideRun", "FrequencyRun",
        "CompareRun", "FatigueRun", "SpringRun", "SweepRun", "AssessRun", "UncertaintyRun", "History",
        "Spectrum", "ModelError")

__all__ = ["__version__", *_API]


def __getattr__(name: str):          # PEP 562: import the API (and Exudyn) only when it is used
    if name in _API:
        from metro_exudyn import api
        return getattr(api, name)
    raise AttributeError(f"module 'metro_exudyn' has no attribute {name!r}")


def __dir__():
    return sorted(__all__)
