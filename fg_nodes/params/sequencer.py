"""The sequencer's parameter model: the force strategy, its gains and the one strategy check.

:class:`SequencerParams` is what the sequencer node, the host, ``fg stability`` and the
experiment tools read sequencer parameters through. Its :meth:`~SequencerParams.validate`
holds every rule that does not depend on the arm's configuration: the fixel layout is
deterministic and suits ``fixel_friction``, Appendix A's test 1 (v0 against the
fixels) and test 3 (A positive definite) pass, and the force-strategy controller can
be built. :meth:`~SequencerParams.strategy_check` adds the configuration-dependent
force-feedback stability limit at a Jacobian: the node runs it at the arm's current
configuration (``joint_configuration`` before the first ``/joint_states``), ``fg
stability`` at ``joint_configuration`` (or a given J). Both call the same function
(:func:`fg_nodes.core.sequence.validate_strategy`) with the same values, so they give
the same verdict.

Units: SI throughout (m, rad, s, N, N·m); joint vectors over (q1, q2, q4), task vectors
over (x, y, θz) in base_link.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fg_nodes.core.control import AccommodationParams, NACParams
from fg_nodes.core.peg import PegInsertion
from fg_nodes.core.sequence import (
    StrategyCheck,
    check_design_tests,
    check_fixel_friction,
    fixel_wrench_matrix,
    single_b_des,
    validate_strategy,
)
from fg_nodes.core.sequencer import SequencerSettings
from fg_nodes.core.stability import DriveModel, StabilityReport
from fg_nodes.core.stability import stability_report as core_stability_report
from fg_nodes.params._fields import SequencerFields

__all__ = [
    "CONTROLLERS",
    "LIVE_GAINS",
    "STRATEGY_PARAMETERS",
    "SequencerParams",
    "check_experiment",
    "twist_multiples",
]

#: parameters that define the force strategy and its gains
STRATEGY_PARAMETERS = frozenset(
    {
        "controller",
        "accommodation_matrix",
        "nominal_twist",
        "nominal_twist_multiple",
        "g_v",
        "b_des",
        "k_v",
        "k_des",
        "nac_space",
        "nac_admittance",
        "nac_compensation_time_constant",
        "max_stable_gain",
        "allow_unstable_gains",
        "fixel_positions",
        "fixel_normals",
    }
)

#: strategy parameters that may change during an align step (tuning live, as on the
#: thesis' host): the controller keeps its state and uses the new gains from the next tick
LIVE_GAINS = frozenset({"g_v", "b_des", "k_v", "k_des"})


def _joint_gain(value: float | tuple[float, ...]) -> NDArray[np.float64]:
    if isinstance(value, float):
        return np.full(3, value)
    return np.asarray(value, dtype=np.float64)


@dataclass(frozen=True)
class SequencerParams(SequencerFields):
    """The sequencer's parameters, typed and validated (see the module docstring)."""

    @property
    def A(self) -> NDArray[np.float64]:
        """The accommodation matrix, 3×3, (m/s)/N, (m/s)/(N·m), (rad/s)/N, (rad/s)/(N·m)."""
        return np.asarray(self.accommodation_matrix, dtype=np.float64).reshape(3, 3)

    @property
    def v0(self) -> NDArray[np.float64]:
        """The nominal twist actually commanded, n·v0 (m/s, m/s, rad/s)."""
        return np.asarray(self.nominal_twist, dtype=np.float64) * self.nominal_twist_multiple

    @property
    def b_des_task(self) -> NDArray[np.float64]:
        """B_des per task axis; a single b is the thesis' (b, b, b l²)."""
        if isinstance(self.b_des, float):
            return np.asarray(single_b_des(self.b_des, self.fixel_positions), dtype=np.float64)
        return np.asarray(self.b_des, dtype=np.float64)

    @property
    def g_v_joint(self) -> NDArray[np.float64]:
        """Accommodation's velocity gain G_v per joint, N·m·s/rad."""
        return _joint_gain(self.g_v)

    @property
    def k_v_joint(self) -> NDArray[np.float64]:
        """NAC's inner velocity gain K_v per joint, N·m·s/rad."""
        return _joint_gain(self.k_v)

    @property
    def velocity_gain(self) -> NDArray[np.float64]:
        """The velocity-loop gain the servo board applies: G_v or K_v, as the controller."""
        return self.g_v_joint if self.controller == "accommodation" else self.k_v_joint

    def wrench_matrix(self, fixture_yaw: float = 0.0) -> NDArray[np.float64]:
        """W, the unit fixel wrenches in base axes about the fixture origin."""
        return fixel_wrench_matrix(self.fixel_positions, self.fixel_normals, fixture_yaw)

    def validate(self) -> None:
        """The configuration-independent rules (module docstring); raise naming the test."""
        check_fixel_friction(self.fixel_positions, self.fixel_normals, self.fixel_friction)
        check_design_tests(self.A, self.v0, self.wrench_matrix())
        self.controller_params()

    def controller_params(self) -> AccommodationParams | NACParams:
        """The force-strategy controller's parameters (no torque limit: the servo clips)."""
        if self.controller == "accommodation":
            return AccommodationParams.create(self.A, self.v0, self.g_v_joint, n=3)
        return NACParams.create(
            self.A,
            self.v0,
            self.b_des_task,
            self.k_v_joint,
            n=3,
            k_des=list(self.k_des),
            space=self.nac_space,
            admittance=self.nac_admittance,
            compensation_time_constant=self.nac_compensation_time_constant,
        )

    def settings(self) -> SequencerSettings:
        """What the core tick needs: the controller, the fixels, completion, the period."""
        return SequencerSettings(
            strategy=self.controller_params(),
            fixel_positions=self.fixel_positions,
            fixel_normals=self.fixel_normals,
            fixel_friction=self.fixel_friction,
            completion_force=self.completion_force,
            period=self.period,
            force_limit=self.force_limit,
            back_off_distance=self.back_off_distance,
            insertion=self.insertion,
        )

    def insertion(self) -> PegInsertion:
        """A fresh peg-in-slot insertion for an insert step (fg_nodes.core.peg)."""
        w, h = self.insert_peg_size
        x, y, a = self.insert_peg_pose
        sx, sy, sa = self.insert_slot_guess
        c, r = self.insert_compliance
        return PegInsertion(
            (w, h),
            (x, y, a),
            (sx, sy, sa),
            self.insert_slot_depth,
            friction=self.insert_friction,
            compliance=(c, r),
            every=self.insert_every,
            speed=self.insert_speed,
            slide=self.insert_slide,
            feel=self.insert_feel,
            force_noise=self.insert_force_noise,
            moment_noise=self.insert_moment_noise,
        )

    def stability_report(self, J: ArrayLike) -> StabilityReport:
        """The force-feedback stability report of this set at Jacobian ``J`` (no verdict)."""
        nac = self.controller == "nac"
        return core_stability_report(
            self.A,
            J,
            self.max_stable_gain,
            self.controller,
            g_v=None if nac else self.g_v_joint,
            b_des=self.b_des_task if nac else None,
            nac_space=self.nac_space,
            nac_admittance=self.nac_admittance if nac else "additive",
            compensation_time_constant=self.nac_compensation_time_constant,
            period=self.period,
            drive=self._drive(),
        )

    def _drive(self) -> DriveModel | None:
        """The plant's drives, for the designed NAC law's check (None otherwise)."""
        if self.controller == "nac" and self.nac_admittance == "designed":
            from fg_nodes.loaders import plant_drive

            return plant_drive()
        return None

    def strategy_check(
        self, J: ArrayLike, *, allow_unstable_gains: bool | None = None
    ) -> StrategyCheck:
        """Test 1, test 3 and the force-feedback stability limit at Jacobian ``J``.

        Raises :class:`fg_nodes.core.sequence.StrategyRejectedError` naming the failing
        test; an exceeded limit is tolerated with ``allow_unstable_gains`` (default the
        parameter's value).
        """
        allow = self.allow_unstable_gains if allow_unstable_gains is None else allow_unstable_gains
        nac = self.controller == "nac"
        return validate_strategy(
            self.A,
            self.v0,
            self.wrench_matrix(),
            J,
            self.controller,
            g_v=None if nac else self.g_v_joint,
            b_des=self.b_des_task if nac else None,
            max_stable_gain=self.max_stable_gain,
            allow_unstable_gains=allow,
            nac_space=self.nac_space,
            nac_admittance=self.nac_admittance,
            compensation_time_constant=self.nac_compensation_time_constant,
            period=self.period,
            drive=self._drive(),
        )


#: the force-strategy controllers (the choices of the sequencer's ``controller``)
CONTROLLERS: tuple[str, ...] = SequencerParams.choices("controller")


#: the nominal-twist multiple of the thesis' section 5.2 alignment runs (the default of
#: ``fg experiment alignment``): the base twist is fitted on Table II's n = 1 row, and
#: 3 of it puts the first contact 1.2 s after the start (configs/thesis/alignment.yaml)
ALIGNMENT_MULTIPLE: int = 3


def twist_multiples() -> range:
    """The nominal-twist multiples n the sequencer takes (``nominal_twist_multiple``)."""
    lo, hi = SequencerParams.bounds("nominal_twist_multiple")
    return range(int(lo if lo is not None else 1), int(hi if hi is not None else 1) + 1)


def check_experiment(controller: str, n: int) -> str:
    """"" if the sequencer takes ``controller`` and ``nominal_twist_multiple`` n, else why."""
    return SequencerParams.check_value("controller", controller) or SequencerParams.check_value(
        "nominal_twist_multiple", n
    )
