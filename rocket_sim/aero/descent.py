"""The airframe's own drag under a canopy.

The paper's 3-DOF descent (40) counts the canopy's C_D A only. The airframe hangs below it on the shock
cord and adds its own drag: a section hung from one end is a pendulum in the flow and trails along it,
so the airframe meets the air end-on, its blunt aft end (or the open end of a separated section) facing
the flow. Its drag is then that of a flat-faced cylinder in axial flow, C_D = 0.82 on its cross-section
for a length-to-diameter ratio of 2 and more (Hoerner, *Fluid-Dynamic Drag*, 1965, p. 3-12, Fig. 33;
friction over the length included). A section swinging or lying across the flow would add more (up to
about 1.2 times its side area broadside, ibid. p. 3-9); that is not assumed here, and a description
gives a measured value as a parachute's ``body_cda``.

What the fleet's logs say about this choice is in docs/validation.md (the descent-rate table of
``rocket-sim validate --fleet``).
"""
from __future__ import annotations

STREAMER_C_D = 0.8
"""A streamer's drag coefficient on its strip area where none is given (OpenRocket computes its own,
"auto"): a typical value; the importer says so in a warning."""
C_D_HANGING = 0.82
"""Drag coefficient of the airframe hanging end-on in the flow, on its reference area (Hoerner 3-12)."""


def hanging_drag_area(reference_area: float) -> float:
    """C_D A (m^2) of the airframe hanging below a canopy, for its reference area (m^2)."""
    return C_D_HANGING * reference_area
