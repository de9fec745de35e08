"""The plant as a linear state-space model, for python-control and friends.

State x = (θ [rad], ω [rad/s], i [A]), input u = v [V] (docs/model.md §1)::

    θ̇ = ω
    J ω̇ = k_t i − b ω              (− τ_c tanh(ω/ω_ε) − τ_load: not in the linear model)
    L i̇ = v − R i − k_m ω

y = x (C = I, D = 0). Coulomb friction and the load torque are left out: they
are not linear in x and v (a warning says so when the parameters have τ_c > 0).
"""
from __future__ import annotations

import warnings

import numpy as np

__all__ = ["state_space"]


def state_space(plant=None, *, as_control: bool | None = None):
    """(A, B, C, D) of the linear plant with state (θ [rad], ω [rad/s], i [A]) and input v [V].

    plant: a ``dcservo.MotorParameters`` (or anything with its fields:
    resistance_ohm [Ω], inductance_h [H], torque_constant_nm_per_a [N·m/A],
    backemf_constant_v_s_per_rad [V·s/rad], inertia_kgm2 [kg·m²],
    viscous_friction_nm_s_per_rad [N·m·s/rad]) or a ``DcMotor``; default: the
    QUBE-Servo 2 without attachment.

    Returns NumPy arrays A (3×3), B (3×1), C (3×3 identity), D (3×1 zeros).
    With ``as_control=True`` returns a ``control.StateSpace`` instead (needs the
    python-control package); with ``as_control=None`` (default) the tuple.
    """
    if plant is None:
        from . import extension
        plant = extension().qube_servo_2()
    if hasattr(plant, "parameters") and not hasattr(plant, "resistance_ohm"):
        plant = plant.parameters  # a DcMotor
    R = float(plant.resistance_ohm)
    L = float(plant.inductance_h)
    kt = float(plant.torque_constant_nm_per_a)
    km = float(plant.backemf_constant_v_s_per_rad)
    J = float(plant.inertia_kgm2)
    b = float(getattr(plant, "viscous_friction_nm_s_per_rad", 0.0))
    if not (R > 0 and L > 0 and J > 0):
        raise ValueError(f"need R > 0, L > 0, J > 0 (got R = {R} Ω, L = {L} H, J = {J} kg·m²)")
    if float(getattr(plant, "coulomb_friction_nm", 0.0)) > 0:
        warnings.warn("coulomb_friction_nm > 0 is not in the linear model", stacklevel=2)
    A = np.array([[0.0, 1.0, 0.0],
                  [0.0, -b / J, kt / J],
                  [0.0, -km / L, -R / L]])
    B = np.array([[0.0], [0.0], [1.0 / L]])
    C = np.eye(3)
    D = np.zeros((3, 1))
    if as_control:
        try:
            import control
        except ImportError as e:
            raise ImportError("as_control=True needs python-control (pip install control)") from e
        return control.StateSpace(A, B, C, D)
    return A, B, C, D
