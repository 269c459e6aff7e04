"""Streamed ride records: incremental Welch and rainflow against the whole-record estimators, the
streamed ride's summary against the in-memory one, and peak memory flat in the duration (slow)."""
from __future__ import annotations

import json
import os
import subprocess
import sys
import time

import numpy as np
import pytest
import rainflow

from metro_exudyn.analysis.fatigue import turning_points
from metro_exudyn.analysis.incremental import RainflowCounter, WelchSum
from metro_exudyn.analysis.spectra import cross_psd, psd


def _chunks(n, rng, sizes=(1, 2, 3, 57, 999, 1000, 4321)):
    a = 0
    while a < n:
        b = min(n, a + int(rng.choice(sizes)))
        yield a, b
        a = b


@pytest.mark.parametrize("n, segment_s", [(30011, 2.0), (5000, 2.0), (12345, 0.37), (700, 2.0)])
def test_incremental_welch_equals_scipy_welch_on_the_whole_record(n, segment_s):
    rng = np.random.default_rng(n)
    fs = 2500.0
    x = np.cumsum(rng.standard_normal((n, 3)), axis=0) + 300e6     # channels, a large mean as a stress
    y = rng.standard_normal(n)
    w, wc, w1 = WelchSum(n, fs, segment_s=segment_s), WelchSum(n, fs, segment_s=segment_s, cross=True), \
        WelchSum(n, fs, segment_s=segment_s)
    for a, b in _chunks(n, rng):
        w.add(x[a:b])
        wc.add(x[a:b, 0], y[a:b])
        w1.add(y[a:b])
    whole = psd(x.T, fs, segment_s=segment_s)
    got = w.result()
    assert got.n_segments == whole.n_segments and got.nperseg == whole.nperseg
    assert got.n_avg_equivalent == whole.n_avg_equivalent
    np.testing.assert_array_equal(got.f, whole.f)
    np.testing.assert_allclose(got.S, whole.S, rtol=1e-10, atol=0)
    np.testing.assert_allclose(w1.result().S, psd(y, fs, segment_s=segment_s).S, rtol=1e-10, atol=0)
    f, sxy = cross_psd(x[:, 0], y, fs, segment_s=segment_s)
    np.testing.assert_allclose(wc.result()[1], sxy, rtol=1e-10, atol=1e-12 * np.max(np.abs(sxy)))


def test_incremental_welch_refuses_a_short_feed():
    w = WelchSum(100, 10.0, segment_s=2.0)
    w.add(np.zeros(99))
    with pytest.raises(ValueError, match="99 samples, 100 announced"):
        w.result()


def _series(kind, n, rng):
    if kind == "walk":
        return np.cumsum(rng.standard_normal(n))
    if kind == "plateaus":      # repeated values, plateaus at reversals and at the ends
        return np.repeat(np.round(np.cumsum(rng.standard_normal(n // 4 + 1))), rng.integers(1, 4, n // 4 + 1))[:n]
    if kind == "narrow":        # a narrow-band stress with rare large cycles
        t = np.arange(n) / 2500.0
        return 300e6 + 5e6 * np.sin(2 * np.pi * 58 * t) * (1 + rng.standard_normal(n) ** 3 / 10)
    return np.full(n, 3.0)      # constant


@pytest.mark.parametrize("kind", ["walk", "plateaus", "narrow", "constant"])
@pytest.mark.parametrize("n", [1, 2, 5, 20000])
def test_incremental_rainflow_gives_the_package_s_cycles_on_the_whole_record(kind, n):
    rng = np.random.default_rng(n + len(kind))
    x = _series(kind, n, rng)
    rc = RainflowCounter()
    got = []
    for a, b in _chunks(n, rng):
        got += list(zip(*rc.add(x[a:b])))
    got += list(zip(*rc.finish()))
    today = [c[:3] for c in rainflow.extract_cycles(turning_points(x))] if turning_points(x).size > 1 else []
    assert got == today                                   # the same cycles, in the same order, bit for bit
    if kind != "constant":
        assert got == [c[:3] for c in rainflow.extract_cycles(x)]      # and the package on the raw record


def _flat(o, p=""):
    if isinstance(o, dict):
        for k, v in o.items():
            yield from _flat(v, f"{p}.{k}")
    elif isinstance(o, (list, tuple, np.ndarray)):
        for i, v in enumerate(o):
            yield from _flat(v, f"{p}[{i}]")
    else:
        yield p, o


def test_streamed_ride_summary_equals_the_in_memory_summary(monkeypatch):
    """A 5 s ride (4 s analysed) in chunks of 777 rows: every number of the summary within 1e-12 of
    the in-memory ride's (scalars) and every PSD within 1e-12 of its largest bin."""
    from metro_exudyn.solvers import ride_records
    from metro_exudyn.solvers.ride import RideSettings
    from metro_exudyn.studies import ride_study
    monkeypatch.setattr(ride_records, "CHUNK_ROWS", 777)
    s = RideSettings(duration=5.0, run_in=1.0)
    mem = ride_study.summarise(ride_study.simulate(settings=s))
    streamed = ride_study.simulate(settings=s, records="stream")
    assert streamed.streamed and streamed.store.path.is_file()
    got = ride_study.summarise(streamed)
    path = streamed.store.path
    streamed.close()
    assert not path.exists()                       # the records go with the ride
    skip = ("wall", "_psd", "inputs")
    a = {k: v for k, v in _flat(mem) if not any(s in k for s in skip)}
    b = {k: v for k, v in _flat(got) if not any(s in k for s in skip)}
    assert a.keys() == b.keys()
    for k, v in a.items():
        if isinstance(v, float):
            assert b[k] == pytest.approx(v, rel=1e-12, abs=0), k
        else:
            assert b[k] == v, k
    for k, v in mem["_psd"].items():
        np.testing.assert_allclose(got["_psd"][k], v, rtol=0, atol=1e-12 * np.max(np.abs(v)), err_msg=k)


def test_streamed_records_refused_for_the_helix_springs():
    from metro_exudyn.model.config import ModelError
    from metro_exudyn.solvers.ride import RideSettings, run_ride
    with pytest.raises(ModelError, match="stream with the chain springs"):
        run_ride(None, None, None, RideSettings(spring_model="helix"), records="stream")


def _ride_rss(duration: float) -> tuple[float, float, float]:
    """(peak_rss_MB the ride reports, sim-s per wall-s, wall s of the whole command)."""
    env = {**os.environ, "METRO_EXUDYN_CACHE": os.environ.get("METRO_EXUDYN_CACHE", "/tmp/mx-cache")}
    t = time.perf_counter()
    p = subprocess.run([sys.executable, "-m", "metro_exudyn", "ride", "--duration", f"{duration:g}", "--json",
                        "--no-progress"], capture_output=True, text=True, env=env)
    assert p.returncode == 0, p.stderr[-2000:]
    s = json.loads(p.stdout)
    return s["peak_rss_MB"], s["sim_seconds_per_wall_second"], time.perf_counter() - t


@pytest.mark.slow
def test_peak_memory_of_a_ride_does_not_grow_with_its_duration():
    """`ride --duration 450 --json` against the default 60 s: peak RSS within 30 % and below 1500 MB
    (in-memory records: 642 MB at 60 s, 2126 MB at 240 s).

    Measured (load ~4 on the 2 cores, the two rides side by side): 175.4 MB at 60 s, 207.0 MB at
    450 s (18 % apart; 29.5 % before the realisation was built a block of lines at a time and its
    grid no longer held). The 450 s ride takes 5-9 min wall (1.6 simulated s per wall s idle, 0.8 at
    that load), the 60 s ride ~1 min: this test adds 6-10 min to `make test`."""
    short, _, _ = _ride_rss(60.0)
    long, _, _ = _ride_rss(450.0)
    assert long <= 1500.0
    assert abs(long - short) / short < 0.30, (short, long)


def test_peak_rss_is_the_ride_s_own_not_its_parent_s():
    """Linux keeps ru_maxrss across execve: a ride started from a large process must not report the
    parent's peak (a test session of 2.4 GB made a 240 s ride read 2483 MB)."""
    big = bytearray(600 * 1024 * 1024)
    big[::4096] = b"\x01" * len(big[::4096])          # touch every page: resident
    code = "from metro_exudyn.solvers.ride_records import peak_rss_MB; print(peak_rss_MB())"
    child = float(subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout)
    assert child < 400.0, child
    del big
