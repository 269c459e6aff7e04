"""The ride's pre-step bookkeeping when Exudyn rejects and shrinks steps (solvers/step_clock.py).

A fake integrator drives StepClock as Exudyn's adaptive step does (a rejected step retried at half
its size, the step grown again off the grid) over a state that is linear in time, x(t) = 3 t + 1:
every record time must then hold x exactly, whether the state was on the grid or interpolated, and
the roughness position must be the end time's.  On the grid, without rejections, the records are
the fixed-step ride's: each record time once, the current state.
"""
from __future__ import annotations

import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from metro_exudyn.solvers.step_clock import StepClock

DT, EVERY = 2e-4, 2


def _drive(clock: StepClock, schedule, end_time: float):
    """Integrate x(t) = 3 t + 1 with the step sizes of ``schedule`` (a size, or (size, "reject"): that
    attempt fails first and is retried at half its size); returns the records and roughness positions."""
    x = lambda t: 3.0 * t + 1.0  # noqa: E731
    t, start, records, rough = 0.0, None, {}, []
    for h in schedule:
        attempts = [h[0], h[0] / 2] if isinstance(h, tuple) else [h]
        for i, size in enumerate(attempts):
            t_end = min(t + size, end_time)
            rec, keep, k, w = clock.step(t_end)
            if rec is not None:
                j, wr = rec
                records.setdefault(j, []).append(x(t) if wr is None else start + wr * (x(t) - start))
            if keep:
                start = x(t)
            rough.append((t_end, k, w))
            if i == len(attempts) - 1:
                t = t_end
        if t >= end_time - 1e-9 * DT:
            break
    return records, rough


def test_fixed_steps_record_every_record_time_once_from_the_state():
    n_steps = 20
    clock = StepClock(DT, EVERY, n_steps // EVERY + 1, n_steps)
    records, rough = _drive(clock, [DT] * n_steps, n_steps * DT)
    # the final state is recorded after the integration (ride.py), the pre-steps see the others
    assert sorted(records) == list(range(n_steps // EVERY))
    for j, values in records.items():
        assert values == [3.0 * j * EVERY * DT + 1.0]
    assert [(k, w) for _, k, w in rough] == [(k, 0.0) for k in range(1, n_steps + 1)]


def test_rejected_and_shrunk_steps_record_the_state_at_every_record_time():
    n_steps = 40
    # a rejection at step 3, quarter steps, then 0.75 dt steps (Exudyn's growth leaves the grid)
    schedule = [DT, DT, (DT, "reject"), DT / 4, DT / 4, DT / 4, 0.75 * DT, 0.75 * DT, 0.75 * DT] + [DT] * 60
    clock = StepClock(DT, EVERY, n_steps // EVERY + 1, n_steps)
    records, rough = _drive(clock, schedule, n_steps * DT)
    assert sorted(records) == list(range(n_steps // EVERY))
    for j, values in records.items():
        assert values == [pytest.approx(3.0 * j * EVERY * DT + 1.0, rel=1e-12)]   # once, a retry too
    for t_end, k, w in rough:
        assert (k + w) * DT == pytest.approx(t_end, rel=1e-9) and 0.0 <= w < 1.0


@settings(max_examples=60, deadline=None)
@given(st.lists(st.sampled_from([DT, DT / 2, DT / 4, 0.75 * DT, 0.3 * DT, (DT, "reject"), (DT / 2, "reject")]),
                min_size=5, max_size=80))
def test_any_step_sequence_records_each_passed_record_time(schedule):
    n_steps = 30
    end = n_steps * DT
    clock = StepClock(DT, EVERY, n_steps // EVERY + 1, n_steps)
    records, _ = _drive(clock, list(schedule) + [DT] * 2 * n_steps, end)
    assert sorted(records) == list(range(n_steps // EVERY))
    for j, values in records.items():
        assert len(values) == 1 and math.isclose(values[0], 3.0 * j * EVERY * DT + 1.0, rel_tol=1e-12)


def test_the_final_record_is_the_rides_when_the_end_is_on_the_record_grid():
    """A last tiny step to the end time (Exudyn's float steps) must not record the end index early;
    with an odd number of steps the last record time lies before the end and a pre-step takes it."""
    for n_steps, last_by_pre_step in ((20, False), (21, True)):
        clock = StepClock(DT, EVERY, n_steps // EVERY + 1, n_steps)
        records, _ = _drive(clock, [DT] * (n_steps - 1) + [DT * (1 - 1e-9), DT], n_steps * DT)
        assert (n_steps // EVERY in records) is last_by_pre_step
