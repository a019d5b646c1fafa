"""The piezoelectric layers' data shared by the ``pzt`` and ``pzt-twist`` actuators.

The paper's plate (Fig. 2, Eqs. 18–21; ``docs/theory.md`` §9.8): two PZT layers, top and
bottom, of thickness t_P and modulus (E_L)_a at a distance Z_ma from the mid-plane, over the
chord 2b of a wing of semispan l, the typical section at ``station``·l. Actuated with opposite
strains ε, they induce a twisting moment (a torque about the span axis, N·m)

    M_y = 4 b (E_L)_a ε t_P Z_ma,

which the bend/twist coupling turns entirely into twist (the paper's assumption). ε is the free
actuation strain d₃₁ V / t_P, so the strain limit and the voltage limit each bound it.
"""

from __future__ import annotations

from aeroscale.settings import Settings, setting

INCH = 0.0254
FOOT = 0.3048
PSI = 4.4482216152605 / INCH**2  # lbf/in² in Pa


class PiezoLayerSettings(Settings):
    """The wing's span and the PZT layers (defaults: the paper's plate)."""

    semispan: float = setting(
        26.33 * FOOT,
        description="Wing semispan l (paper: 26.33 ft).",
        unit="m",
        gt=0.0,
        examples=["26.33 ft"],
    )
    station: float = setting(
        0.75,
        description="Spanwise station of the typical section, fraction of l (Eq. 21 uses 0.75).",
        gt=0.0,
        le=1.0,
    )
    actuator_thickness: float = setting(
        0.11667 * INCH,
        description="t_P of one PZT layer (paper: 0.11667 in).",
        unit="m",
        gt=0.0,
    )
    actuator_arm: float = setting(
        0.70117 * INCH,
        description="Z_ma, distance of the PZT layers from the mid-plane (paper: 0.70117 in).",
        unit="m",
        gt=0.0,
    )
    actuator_modulus: float = setting(
        8.70e6 * PSI,
        description="(E_L)_a, modulus of the PZT layers (paper: 8.70 Mpsi).",
        unit="Pa",
        gt=0.0,
        examples=["8.7 Mpsi"],
    )
    d31: float = setting(
        7.09e-9 * INCH,
        description="Piezoelectric coefficient d₃₁ (paper: 7.09e-9 in/V).",
        unit="m/V",
        gt=0.0,
        examples=["7.09e-9 in/V"],
    )
    max_strain: float = setting(2e-4, description="Actuation strain limit (200 µε).", gt=0.0)
    max_voltage: float = setting(200.0, description="Voltage limit.", unit="V", gt=0.0)

    def torque_per_strain(self, semichord: float) -> float:
        """4 b (E_L)_a t_P Z_ma: the layers' twisting moment per unit actuation strain, N·m."""
        return 4.0 * semichord * self.actuator_modulus * self.actuator_thickness * self.actuator_arm

    def strain_limit(self) -> float:
        """The largest actuation strain: min(max_strain, d₃₁ max_voltage / t_P)."""
        return min(self.max_strain, self.d31 * self.max_voltage / self.actuator_thickness)

    def voltage(self, strain: float) -> float:
        """V = ε t_P / d₃₁."""
        return strain * self.actuator_thickness / self.d31
