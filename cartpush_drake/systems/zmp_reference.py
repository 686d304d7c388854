"""ZmpReference: the footstep plan's ZMP reference as a preview window."""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from cartpush_drake.gait import FootstepPlan


class ZmpReference(LeafSystem):
    """The ZMP reference over the preview window, with the friction offset.

    At time ``t`` (tick ``k = round(t/T)``) the window holds the reference at
    ticks ``k … k+N`` plus the ``zmp_offset`` input (the paper's
    ``mu m_o Z_c / M_c`` on x, eq. 5/9; on a uniform slope the scheduler adds
    the slope's lean ``Z_c tan θ`` and load terms, see
    :func:`cartpush_drake.dynamics.zmp_offset`), beyond the plan's end the last
    value.

    .. pydrake_system::

        name: ZmpReference
        input_ports:
        - zmp_offset
        output_ports:
        - zmp_ref_window
        - zmp_ref

    Ports:
        zmp_offset: offset added to the reference (x, y) [m], world frame.
        zmp_ref_window: ``[x_k … x_{k+N}, y_k … y_{k+N}]`` [m], size 2(N+1),
            offset included.
        zmp_ref: the plan's reference at ``t`` without offset (x, y) [m].

    Args:
        plan: the footstep plan.
        period: control period T [s].
        n_preview: preview length N [ticks].
        duration: the longest simulated time that will be asked for [s].
    """

    def __init__(self, plan: FootstepPlan, period: float, n_preview: int, duration: float):
        super().__init__()
        self._period = period
        self._n = n_preview
        t_end = duration + (n_preview + 2) * period
        self._ref = plan.sampled_reference(period, t_end)  # (K, 2), immutable
        self.zmp_offset_input = self.DeclareVectorInputPort("zmp_offset", 2)
        self.zmp_ref_window_output = self.DeclareVectorOutputPort(
            "zmp_ref_window", 2 * (n_preview + 1), self._CalcWindow
        )
        self.zmp_ref_output = self.DeclareVectorOutputPort(
            "zmp_ref", 2, self._CalcRef, prerequisites_of_calc={self.time_ticket()}
        )

    def window_at(self, t: float, offset=(0.0, 0.0)) -> np.ndarray:
        """The (N+1, 2) window at time ``t`` [s] with ``offset`` [m] added."""
        k = int(round(t / self._period))
        idx = np.minimum(np.arange(k, k + self._n + 1), len(self._ref) - 1)
        return self._ref[idx] + np.asarray(offset)

    def _CalcWindow(self, context, output: BasicVector):
        w = self.window_at(context.get_time(), self.zmp_offset_input.Eval(context))
        output.SetFromVector(np.concatenate([w[:, 0], w[:, 1]]))

    def _CalcRef(self, context, output: BasicVector):
        k = min(int(round(context.get_time() / self._period)), len(self._ref) - 1)
        output.SetFromVector(self._ref[k])
