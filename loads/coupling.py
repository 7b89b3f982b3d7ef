"""What every aerodynamic coupling shares: the pre-step timing.

A coupling is the model's pre-step update, ``coupling(model, t)``. The model calls it before
each step with the state at the step's start (``t`` is the step's end time, ``model.step_size``
the step; 0 at the update after a run's last step). Exudyn holds the loads constant over the
step, which acts like their value at mid-step; with ``midstep`` (the default of every coupling)
they are evaluated there: at the time ``t - h + h/2`` and at the structural states moved
``lead = h/2`` ahead (second-order Taylor step of the body states, :meth:`Body.states`).
Subclasses implement :meth:`Coupling.update` and declare their channels.
"""
from __future__ import annotations

from turbines.channels import ChannelSet


class Coupling:
    """Base of the load couplings (module docstring)."""

    #: the channels :meth:`channels` returns (declared where they are produced)
    CHANNELS = ChannelSet(())

    def __init__(self, midstep: bool = True):
        self.midstep = midstep

    def timing(self, model, t: float) -> tuple[float, float]:
        """(evaluation time [s], lead [s]) of the loads for the step ending at ``t``."""
        h = model.step_size
        lead = 0.5 * h if self.midstep else 0.0
        return t - h + lead, lead

    def __call__(self, model, t: float) -> None:
        t_eval, lead = self.timing(model, t)
        self.update(model, t_eval, lead)

    def update(self, model, t_eval: float, lead: float) -> None:  # pragma: no cover
        """Read the states ``lead`` ahead, compute the loads at ``t_eval``, apply them."""
        raise NotImplementedError

    def save_state(self):
        """The coupling's own states (induction, unsteady aerodynamics) to restore with the
        model's when a run is repeated from a saved state; None for a stateless coupling."""
        return None

    def restore_state(self, saved) -> None:
        """Return to a :meth:`save_state` state."""

    def channels(self, model) -> dict:
        """Channel name -> (value, unit) of the last update."""
        return {}
