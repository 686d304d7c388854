"""PreviewController: Kajita's ZMP preview servo at the control period."""

from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem

from cartpush_drake.preview import PreviewConfig, PreviewGains


class PreviewController(LeafSystem):
    """The preview servo (paper eq. 10) as a 10 ms periodic discrete update.

    Each tick, per axis: ``e = c X − p_ref(k)``, ``Σe += e``,
    ``u = −G_i Σe − G_x X − Σ_j G_p(j) p_ref(k+j)``, ``X ← A X + b u``, with
    ``A, b, c`` and the gains from the ``gains`` input (so a scheduled load
    changes the output matrix ``c`` and the gains together).

    .. pydrake_system::

        name: PreviewController
        input_ports:
        - zmp_ref_window
        - gains
        - zmp_offset
        output_ports:
        - com_plan
        - zmp_plan
        - zmp_model

    Ports:
        zmp_ref_window: from :class:`ZmpReference`, size 2(N+1) [m].
        gains: a :class:`~cartpush_drake.preview.PreviewGains` (abstract).
        com_plan: planned CoM ``[x, ẋ, ẍ, y, ẏ, ÿ]`` (m, m/s, m/s²), world.
        zmp_offset: optional: the offset the reference window holds at the
            next tick (``ZmpReference.offset``), (x, y) [m], world frame;
            unconnected: ``(gains.offset_x, 0)``.
        zmp_plan: planned physical ZMP ``c X − zmp_offset`` (x, y) [m]: the
            servo's output less the reference's offset (on a route along the
            heading and scaled by the drag ratio in turns).
        zmp_model: the servo's tracked output ``c X`` (eq. 5's p) [m].

    Args:
        config: preview parameters (period, horizon).
        initial_com: CoM (x, y) at t = 0 [m]; velocity and acceleration 0.
    """

    def __init__(self, config: PreviewConfig, initial_com=(0.0, 0.0)):
        super().__init__()
        self._config = config
        self._n = config.n_preview
        self.zmp_ref_window_input = self.DeclareVectorInputPort(
            "zmp_ref_window", 2 * (self._n + 1)
        )
        self.gains_input = self.DeclareAbstractInputPort(
            "gains", AbstractValue.Make(object())
        )
        self.zmp_offset_input = self.DeclareVectorInputPort("zmp_offset", 2)
        x0 = np.array([initial_com[0], 0, 0, initial_com[1], 0, 0], dtype=float)
        self._com_index = self.DeclareDiscreteState(x0)
        self._integral_index = self.DeclareDiscreteState(2)
        self._zmp_index = self.DeclareDiscreteState(np.array(initial_com, dtype=float))
        self._model_index = self.DeclareDiscreteState(np.array(initial_com, dtype=float))
        self.com_plan_output = self.DeclareStateOutputPort("com_plan", self._com_index)
        self.zmp_plan_output = self.DeclareStateOutputPort("zmp_plan", self._zmp_index)
        self.zmp_model_output = self.DeclareStateOutputPort(
            "zmp_model", self._model_index
        )
        self.DeclarePeriodicDiscreteUpdateEvent(
            period_sec=config.period, offset_sec=0.0, update=self._Update
        )

    def _Update(self, context, discrete_state):
        gains: PreviewGains = self.gains_input.Eval(context)
        w = self.zmp_ref_window_input.Eval(context)
        n = self._n + 1
        X = context.get_discrete_state(self._com_index).get_value().copy()
        esum = context.get_discrete_state(self._integral_index).get_value().copy()
        zmp = np.zeros(2)
        model = np.zeros(2)
        for a, ax in enumerate((gains.x, gains.y)):
            xa = X[3 * a : 3 * a + 3]
            ref = w[a * n : (a + 1) * n]
            e = float(ax.c[0] @ xa) - ref[0]
            esum[a] += e
            u = -ax.Gi * esum[a] - float(ax.Gx @ xa) - float(ax.Gp @ ref[1:])
            xa = ax.A @ xa + ax.b[:, 0] * u
            X[3 * a : 3 * a + 3] = xa
            model[a] = float(ax.c[0] @ xa)
        zmp[:] = model
        if self.zmp_offset_input.HasValue(context):
            zmp -= self.zmp_offset_input.Eval(context)
        else:
            zmp[0] -= gains.offset_x
        discrete_state.set_value(self._com_index, X)
        discrete_state.set_value(self._integral_index, esum)
        discrete_state.set_value(self._zmp_index, zmp)
        discrete_state.set_value(self._model_index, model)
