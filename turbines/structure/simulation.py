"""The time-integration loop shared by the assembled models (HAWT and VAWT).

A model subclass builds its Exudyn system in ``self.mbs`` and provides ``channels(time)``,
``channel_units(columns)`` and optionally ``_before_step(t, h)`` (speed ramps, generator
torque). :meth:`SimulationModel.run` then integrates, calls the user's ``on_step`` once per step
(the place to update aerodynamic loads), records channels at a fixed output interval and
returns them as a DataFrame; a run that diverges or is interrupted returns what it recorded,
with ``df.attrs['status']`` saying why it stopped.
"""
from __future__ import annotations

from collections.abc import Callable

import exudyn as exu
import pandas as pd

from ..errors import RunError


def output_steps(output_dt: float, h: float) -> int:
    """Steps per output record: the whole number of steps of ``h`` [s] nearest to
    ``output_dt`` [s], at least 1."""
    return max(1, round(output_dt / h))


def is_step_multiple(output_dt: float, h: float) -> bool:
    """``output_dt`` is a whole multiple of ``h`` (to 1e-9 relative)."""
    k = round(output_dt / h)
    return k >= 1 and abs(k * h - output_dt) <= 1e-9 * output_dt


class SimulationModel:
    """Base of :class:`turbines.structure.hawt.TurbineModel` and
    :class:`turbines.structure.vawt.VawtModel`."""

    threads: int = 1
    status: str = "built"
    #: generalized-alpha spectral radius rho_inf (numerical damping of the highest modes)
    spectral_radius: float = 0.8
    #: the step being integrated [s] while ``run`` calls ``on_step`` (0 at the update after
    #: the last step): the hook sees the step's start state, at ``t - step_size``
    step_size: float = 0.0
    #: the interval of the recorded channels [s] (a whole number of steps)
    output_dt: float = 0.0
    #: further Exudyn simulation settings by dotted path, applied last by :meth:`settings`
    #: (e.g. ``{"timeIntegration.newton.relativeTolerance": 1e-5}``; measured in
    #: benchmarks/structure_options.py)
    solver_options: dict | None = None
    #: node outputs of the current step's start state, memoised while ``run``'s pre-step
    #: hook runs (the state cannot change within it); None outside the hook
    _step_outputs: dict | None = None

    def _init_records(self):
        self._records: list[dict] = []
        self._extra_units: dict = {}

    def settings(self, h: float, end: float, start: float = 0.0) -> exu.SimulationSettings:
        """Generalized-alpha (``spectral_radius``), modified Newton, sparse solver; steps of
        ``h`` from ``start`` to ``end`` [s] (Exudyn integrates from ``startTime``, not from the
        system's current time: a continued run must set it)."""
        s = exu.SimulationSettings()
        ti = s.timeIntegration
        ti.startTime, ti.endTime = start, end
        ti.numberOfSteps = max(1, int(round((end - start) / h)))
        # fixed steps: with adaptive stepping Exudyn's accumulated time can fall short of the
        # end by round-off and take one more step of ~1e-9 s, whose accelerations (and every
        # load recovered from them) are garbage (measured: 630 s at 0.02 s, root moment 1e15
        # N m in the final record)
        ti.adaptiveStep = False
        ti.generalizedAlpha.spectralRadius = self.spectral_radius
        ti.newton.useModifiedNewton = True
        ti.newton.relativeTolerance = 1e-6
        ti.newton.absoluteTolerance = 1.0      # [N]: loads are 1e3..1e7 N
        ti.verboseMode = 0
        s.linearSolver.solverType = exu.LinearSolverType.EigenSparse
        s.parallel.numberOfThreads = self.threads
        s.solution.file.write = False
        s.show.computationTime = False
        s.show.statistics = False
        for path, value in (self.solver_options or {}).items():
            *parents, name = path.split(".")
            target = s
            for p in parents:
                target = getattr(target, p, None)
            if target is None or not hasattr(target, name):
                raise ValueError(f"solver_options: Exudyn has no setting {path!r}")
            setattr(target, name, value)
        return s

    def _solver_statistics(self) -> dict:
        """Steps, Newton iterations and Jacobian updates of the last solve (Exudyn's)."""
        solver = self.mbs.sys.get("dynamicSolver")
        if solver is None:
            return {}
        it = solver.it
        # Exudyn's currentStepIndex is the index of the next step (1 before the first)
        return {"steps": int(it.currentStepIndex) - 1,
                "newton_iterations": int(it.newtonStepsCount),
                "jacobians": int(it.newtonJacobiCount)}

    def _before_step(self, t: float, h: float) -> None:
        """Model-specific work at the start of each step (ramps, generator torque)."""

    def _before_run(self) -> None:
        """Model-specific set-up before the first step of a run."""

    def _before_solve(self, t: float) -> None:
        """Model-specific work after ``on_step``, before Exudyn solves the step ending at
        ``t`` [s] (what the user's update changed is then final)."""

    def channels(self, time: float | None = None) -> dict:  # pragma: no cover - interface
        raise NotImplementedError

    def channel_units(self, columns) -> dict:  # pragma: no cover - interface
        raise NotImplementedError

    @property
    def time(self) -> float:
        """Current simulated time [s]."""
        return self.mbs.systemData.GetTime()

    def run(self, duration: float, h: float = 0.01, on_step: Callable | None = None,
            output_dt: float | None = None, progress: Callable | None = None,
            extra_channels: Callable | None = None) -> pd.DataFrame:
        """Simulate ``duration`` [s] more with step ``h`` [s] and return all records so far.

        ``on_step(model, t)`` is called once per step before it, with the state of the step's
        start and ``t`` its end time; ``extra_channels(model)`` returns a dict of further
        channels as ``(value, unit)`` pairs, recorded with the model's own. Channels are
        recorded on a uniform grid: every k-th step, k = round(``output_dt`` / h) >= 1
        (default ``output_dt`` 0.05 s), so the interval is k h [s] (``df.attrs['output_dt_s']``;
        an interval that is not a multiple of h would alternate between two spacings, which
        spectra and rainflow counts downstream cannot take). ``progress(t, end)`` is called at
        each record. Successive runs continue from the current state.
        """
        if not duration > 0 or not h > 0:
            raise ValueError(f"duration and h must be > 0 (got {duration}, {h})")
        dt_out = output_steps(output_dt or 0.05, h) * h
        self.output_dt = dt_out
        start = self.time
        end = start + duration
        self._next_out = start
        if self._records and self._records[-1]["time"] >= start - 1e-9:
            self._next_out = start + dt_out      # a continued run: its start is recorded
        self._before_run()
        self.step_size = h

        interrupted, failed = [], []

        def prestep(mbs, t):
            self._step_outputs = {}
            try:
                self._before_step(t, h)
                if on_step is not None:
                    on_step(self, t)
                self._before_solve(t)
                if t - h >= self._next_out - 1e-9 * dt_out:
                    # the pre-step hook sees the state of the step's start, t - h: record it
                    # when that time reaches the output grid start + n dt_out
                    self._records.append(self._record(extra_channels, t - h))
                    self._next_out += dt_out
                    if progress is not None:
                        progress(t, end)
            except RunError as exc:      # a component gave up: stop, keep the records
                failed.append(f"failed at t = {t - h:.3f} s: {exc}")
                return False
            except KeyboardInterrupt:
                # Ctrl-C arrives here (Python runs only in this hook during the solve); Exudyn
                # would turn the exception into an error of its own: stop the solve instead
                interrupted.append(t - h)
                return False
            finally:
                self._step_outputs = None
            return True
        self.mbs.SetPreStepUserFunction(prestep)
        self.status = "completed"
        # Exudyn's console notes (a memory-allocation hint about Python pre-step functions,
        # the solver-failure banner) are silenced: failures come back as df.attrs['status']
        exu.config.printToConsole = False
        try:
            exu.SolveDynamic(self.mbs, self.settings(h, end, start), updateInitialValues=True)
            self.step_size = 0.0
            if interrupted or failed:
                self.status = failed[0] if failed else \
                    f"interrupted at t = {interrupted[0]:.3f} s"
                return self.results()
            if on_step is not None:       # loads for the final state, then record it
                on_step(self, self.time)
            self._records.append(self._record(extra_channels))
            if progress is not None:      # the end: a progress display reaches 100 %
                progress(end, end)
        except exu.SolverError as exc:  # pragma: no cover - exercised by the runner tests
            self.status = f"diverged at t = {self.time:.3f} s: {exc}"
        except KeyboardInterrupt:  # pragma: no cover
            self.status = f"interrupted at t = {self.time:.3f} s"
        finally:
            self.step_size = 0.0
            exu.config.printToConsole = True
        return self.results()

    def _record(self, extra, time=None):
        ch = self.channels(time)
        if extra is not None:
            values = extra(self)
            if values.keys() != self._extra_units.keys():    # units once per set of columns
                self._extra_units.update((k, unit) for k, (_, unit) in values.items())
            ch.update((k, v) for k, (v, _) in values.items())
        return ch

    def results(self) -> pd.DataFrame:
        """All records so far, units in ``df.attrs['units']``, ``df.attrs['status']``."""
        df = pd.DataFrame(self._records)
        df.attrs["units"] = {**self.channel_units(df.columns), **self._extra_units}
        df.attrs["output_dt_s"] = self.output_dt
        df.attrs["status"] = self.status
        df.attrs["solver"] = self._solver_statistics()
        return df
