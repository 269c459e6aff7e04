"""The regression cases run once per session, two at a time (the machine has 2 cores), each in a
fresh process as a user runs it; only the cases whose tests were selected run."""
from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor

import pytest
from golden import CASE, run_case


@pytest.fixture(scope="session")
def summaries(request, tmp_path_factory):
    """``{case: Future of its --json summary}``; the ride first, the fatigue case (which reads the
    ride's directory) last."""
    selected = {item.callspec.params["case"] for item in request.session.items
                if "summaries" in getattr(item, "fixturenames", ()) and hasattr(item, "callspec")}
    if "fatigue" in selected:
        selected.add("ride")
    ride_dir = tmp_path_factory.mktemp("regression") / "ride"
    order = sorted(selected, key=lambda n: (n != "ride", n == "fatigue", n))   # the same order every run
    with ThreadPoolExecutor(max_workers=2) as pool:
        futures = {}
        for name in order:
            if name == "fatigue":
                ride = futures["ride"]
                futures[name] = pool.submit(lambda: (ride.result(), run_case(CASE["fatigue"], ride_dir))[1])
            else:
                futures[name] = pool.submit(run_case, CASE[name], ride_dir)
        yield futures
        for f in futures.values():
            f.cancel()
