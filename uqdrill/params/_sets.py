"""Named parameter sets, one function per source (each call returns a fresh object)."""

from __future__ import annotations

import math

from uqdrill.params._model import (
    AnalysisParams,
    BitParams,
    BitTorqueParams,
    BoreholeParams,
    DampingParams,
    DrillStringParams,
    NumericsParams,
    StringParams,
    TopDriveParams,
)

__all__ = ["paper_parameters"]


def paper_parameters() -> DrillStringParams:
    """Parameters of the paper "Stochastic drill-string dynamics via Cosserat rod models".

    Tables 1 (string, top drive, bit, clearance) and 2 (Tucker–Wang law, WOB) of the paper,
    with the PI controller of its §3.2 (Omega = 100 rpm, kp = 200 N m s/rad,
    ki = 100 N m/rad) and epsilon = 2 rad/s of its §3.4.

    The paper does not give the following values; they are our documented choices:

    - damping: viscous mud damping ``translational = 5.0`` N s/m^2, ``rotational = 0.0`` N s
      (the paper names no damping);
    - contact: rock stiffness ``1.0e8`` N/m, wall stiffness ``1.0e5`` N/m^2 (the paper only
      says k_soil keeps the string within the clearance), wall friction off, friction
      regularisation ``1e-2`` m/s;
    - boundary conditions: top held at a fixed height (``axial_mode="fixed"``), bit pinned
      at the hole axis, F in the bit-torque law = dynamic contact force;
    - numerics: generalized-alpha with ``rho_inf = 0.6`` and the tolerances and step limits
      of :class:`NumericsParams`, output every 0.1 s up to 100 s, monitor depths
      500/1500/2500/2900 m, seeded imperfection of 1 mm;
    - analysis: stick threshold 1 rad/s, analysis window from 20 s.

    Returns
    -------
    DrillStringParams
        A fresh parameter set.

    Examples
    --------
    >>> p = paper_parameters()
    >>> p.string.n_elements
    150
    >>> p.bit_torque.a1
    0.003429
    """
    return DrillStringParams(
        string=StringParams(
            n_elements=150,
            length=3.00e3,
            density=8.01e3,
            r_ext=6.35e-2,
            r_int=5.43e-2,
            youngs_modulus=2.07e11,
            shear_modulus=7.96e10,
            poisson_ratio=0.30,
            gravity=9.81,
        ),
        top_drive=TopDriveParams(
            mass=5.08e4,
            rotary_inertia=5.00e2,
            kp=200.0,
            ki=100.0,
            omega_target=100.0 * 2.0 * math.pi / 60.0,
        ),
        bit=BitParams(mass=5.00e2, rotary_inertia=3.94e2),
        borehole=BoreholeParams(clearance=0.01),
        bit_torque=BitTorqueParams(
            a1=3.429e-3,
            a2=5.672e-8,
            a3=1.374e-4,
            a4=9.537e6,
            a5=1.475e3,
            epsilon=2.0,
            wob=1.0e5,
        ),
        damping=DampingParams(),
        numerics=NumericsParams(),
        analysis=AnalysisParams(),
    )
