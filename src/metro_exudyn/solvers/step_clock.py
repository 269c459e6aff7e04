"""Which state a ride's pre-step records, and where between time steps its roughness lies, when
Exudyn may reject and shrink steps.

The ride runs fixed steps dt (records every ``every`` steps), but with ``adaptiveStep`` Exudyn halves
a step whose Newton iteration fails (the stopped runs' clashes: solvers/ride.py), calls the
pre-step again with the smaller end time, and later grows the step again, off the dt grid.  The
pre-step sees only the end time t of the step it prepares; the stored state is that of the last
accepted step.  A t not above the last one attempted means that attempt was rejected.
:meth:`StepClock.step` turns the sequence of t into what to record (the current state when it lies
on the record grid; a record time passed inside an off-grid step by interpolating between the
step's two end states) and the roughness position (a step index and the fraction to the next).
Each record index is handed out once, in order (a retried step does not record its start again; the
final state, on the record grid, is the ride's to record after the integration).  On the grid,
without rejections, it records exactly the states the fixed-step ride recorded.
"""
from __future__ import annotations

GRID_TOLERANCE = 1e-6   # a time within this fraction of a step of a grid time is on the grid


class StepClock:
    """State time and step bookkeeping of a fixed-step ride whose steps Exudyn may shrink."""

    def __init__(self, dt: float, every: int, n_records: int, n_steps: int):
        self.dt, self.inv_dt, self.every = float(dt), 1.0 / float(dt), int(every)
        self.n_records, self.n_steps = int(n_records), int(n_steps)
        self.state_time = 0.0       # time of the stored state [s]
        self._attempted = 0.0       # end time of the last step attempted [s]
        self.start_time = None      # start of the last step that left the grid [s]; None: on the grid
        self._recorded = -1         # the last record index handed out (each once, in order: RecordStore)
        # the final state is recorded after the integration when it lies on the record grid
        self._n_pre = self.n_records - (1 if self.n_steps % self.every == 0 else 0)

    def step(self, t: float):
        """Pre-step of the step ending at ``t`` [s].  Returns ``(record, keep_start, k, w)``:
        ``record`` None, ``(j, None)`` (record j is the current state) or ``(j, w)`` (record j is
        ``w`` of the way from the kept start state to the current one); ``keep_start``: keep the
        current state as the start of an off-grid step (for the next call's interpolation); the
        roughness at t lies ``w`` of the way from step ``k`` to step ``k + 1`` (``w`` 0 on the grid)."""
        if t > self._attempted:
            self.state_time = self._attempted      # the last attempt was accepted
        self._attempted = t
        record = None
        x = self.state_time * self.inv_dt          # inline, not a helper: this runs once per step
        k_state = int(x + 0.5)
        state_on_grid = -GRID_TOLERANCE < x - k_state < GRID_TOLERANCE
        if state_on_grid:
            if k_state % self.every == 0:
                record = (k_state // self.every, None)
        elif self.start_time is not None and self.start_time < self.state_time:
            j = int(self.state_time * self.inv_dt / self.every)     # last record time at or before it
            t_j = j * self.every * self.dt
            if self.start_time < t_j < self.state_time:
                record = (j, (t_j - self.start_time) / (self.state_time - self.start_time))
        if record is not None:
            if self._recorded < record[0] < self._n_pre:
                self._recorded = record[0]
            else:                                   # a retried step's state, or the final one
                record = None
        x = min(t * self.inv_dt, self.n_steps)
        k = int(x + 0.5)
        end_on_grid = -GRID_TOLERANCE < x - k < GRID_TOLERANCE
        keep_start = not (end_on_grid and state_on_grid)
        self.start_time = self.state_time if keep_start else None
        if end_on_grid:
            return record, keep_start, k, 0.0
        k0 = int(x)
        return record, keep_start, k0, x - k0
