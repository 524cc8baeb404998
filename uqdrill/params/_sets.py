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
    Stabiliser,
    StringParams,
    StringSection,
    TopDriveParams,
)

__all__ = ["DATABASE_NUMERICS", "field_string_parameters", "paper_parameters"]

#: The numerics the databases shipped in ``data/`` were computed with: dt_max 0.01 s, rho_inf
#: 0.6 on every component, newton_tol 1e-8 (the defaults of :class:`NumericsParams` are
#: 0.03 s, 0.9 axial and torsional with 0.6 lateral, and 1e-7, see ``NumericsParams.dt_max``).
#: ``paper_parameters().replace(numerics=DATABASE_NUMERICS)`` gives the parameter set of
#: ``data/paper_sweep.h5`` (its hash), so the studies that compare direct runs with the
#: shipped databases, or extend them, keep the numerics of their samples.
DATABASE_NUMERICS = {"dt_max": 0.01, "rho_inf": 0.6, "rho_inf_lateral": 0.6, "newton_tol": 1e-8}

_INCH = 0.0254  # m
# Steel as in Bourgoyne et al., Applied Drilling Engineering: 65.5 lbm/gal = 7849 kg/m^3,
# E = 30e6 psi = 207 GPa; G = E / (2 (1 + 0.3)) = 79.6 GPa (the paper's value).
_STEEL_DENSITY = 7850.0
_STEEL_E = 2.07e11
_STEEL_G = 7.96e10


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
    - numerics: generalized-alpha with the defaults of :class:`NumericsParams` (``dt_max =
      0.03 s``, ``rho_inf = 0.9`` axial and torsional, ``rho_inf_lateral = 0.6``,
      ``newton_tol = 1e-7``; the shipped databases used ``DATABASE_NUMERICS``), output every
      0.1 s up to 100 s, monitor depths
      500/1500/2500/2900 m, seeded imperfection of 1 mm;
    - analysis: stick threshold 3.5 rad/s (33 rpm), analysis window from 20 s.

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


def field_string_parameters() -> DrillStringParams:
    """A string as it is run: 2 700 m of 5-inch drill pipe over 300 m of 6.5-inch collars.

    The paper's set (:func:`paper_parameters`) with its uniform pipe replaced by a stepped
    string in an 8 1/2-inch (215.9 mm) hole, from public tables of API Spec 7-1 / API RP 7G
    (drill pipe and drill collar dimensions and weights) and Bourgoyne, Millheim, Chenevert &
    Young, *Applied Drilling Engineering* (SPE Textbook Series vol. 2, 1986):

    - **drill pipe**, 5 in, 19.50 lb/ft nominal weight: OD 5.000 in (127.0 mm), ID 4.276 in
      (108.6 mm, wall 0.362 in); plain-end weight 17.93 lb/ft (26.7 kg/m, the tube: tool
      joints are not modelled), 2 700 m in elements of 20 m (135 elements);
    - **drill collars**, 6 1/2 in x 2 13/16 in (NC46): OD 165.1 mm, ID 71.4 mm, about 91 lb/ft
      (136.6 kg/m), 300 m (about 33 collars of 30 ft) in elements of 10 m (30 elements): the
      collars weigh 402 kN in air, four times the 100 kN weight on bit, so the neutral point
      lies in the collars;
    - **steel** for both: density 7 850 kg/m^3, E = 207 GPa, G = 79.6 GPa;
    - **borehole**: 8 1/2 in, so the drill pipe's radial clearance is (215.9 - 127.0) / 2 =
      44.45 mm (``borehole.clearance``) and the collars' 25.4 mm;
    - **stabilisers**: two 8 1/2-in stabilisers 1/16 in under gauge (radial clearance
      0.79 mm), 10 m and 30 m above the bit (about one and three collars up), on element
      boundaries; contact stiffness 1e7 N/m each (our choice: a stiff formation);
    - **bit**: the collars are sections of the string here, so the lumped bit is the bit and
      near-bit sub only: 100 kg, 0.6 kg m^2 (a 8 1/2-in bit body, m r^2 / 2) instead of the paper's
      500 kg and 394 kg m^2 lumped BHA.

    Everything else (top drive and PI controller, Tucker-Wang law and WOB, damping,
    numerics, analysis) is the paper's. Bit pinned at the hole axis, as in the paper.

    Returns
    -------
    DrillStringParams
        A fresh parameter set.

    Examples
    --------
    >>> p = field_string_parameters()
    >>> p.string.n_elements, p.string.length, len(p.string.stabilisers)
    (165, 3000.0, 2)
    """
    paper = paper_parameters()
    sections = (
        StringSection(
            name="5 in drill pipe, 19.50 lb/ft",
            length=2700.0,
            r_ext=0.5 * 5.000 * _INCH,
            r_int=0.5 * 4.276 * _INCH,
            element_length=20.0,
            density=_STEEL_DENSITY,
            youngs_modulus=_STEEL_E,
            shear_modulus=_STEEL_G,
        ),
        StringSection(
            name="6 1/2 in x 2 13/16 in drill collars",
            length=300.0,
            r_ext=0.5 * 6.5 * _INCH,
            r_int=0.5 * (2.0 + 13.0 / 16.0) * _INCH,
            element_length=10.0,
            density=_STEEL_DENSITY,
            youngs_modulus=_STEEL_E,
            shear_modulus=_STEEL_G,
        ),
    )
    hole_radius = 0.5 * 8.5 * _INCH
    stabiliser_clearance = 0.5 * (1.0 / 16.0) * _INCH
    stabilisers = tuple(
        Stabiliser(depth=depth, clearance=stabiliser_clearance, stiffness=1.0e7)
        for depth in (2970.0, 2990.0)
    )
    string = StringParams.from_sections(
        sections, stabilisers=stabilisers, gravity=paper.string.gravity
    )
    return paper.replace(
        string=string,
        borehole={"clearance": hole_radius - string.r_ext},
        bit=BitParams(mass=100.0, rotary_inertia=0.6),
    )
