"""Pick-up and slack-off (issue 21, section 3): the top drive moving at a set axial speed
(``top_drive.axial_mode = "velocity"``), the hook load and surface torque of the Cosserat
model's steady motion against the soft string.

- a reference written here, independently of ``uqdrill.params.soft_string``: Johancsik's scalar
  form (inclination and azimuth changes of each element, ``N = sqrt((F dphi sin a)^2 +
  (F da - W sin a)^2)``) with the friction split by the direction of the contact point's
  sliding velocity, checked against the library's vector form (modes ``pick_up``,
  ``slack_off`` and ``moving``);
- a vertical well picked up without wall contact: the hook load is the string's weight plus
  its viscous drag, exactly (the servo's force is the hook load);
- J and S wells (60 elements, wall stiffness 2e6 N/m^2, wall friction 0.25), picked up and
  slacked off at 0.2 m/s, without and with rotation at 100 rpm: the steady hook load and
  torque against the soft string of the same motion;
- the energy balance with the servo's power counted as external work.

What the reference holds besides Johancsik's model, each an exact property of the core's
steady motion (all measured in the docstring of the test):
- the friction law's regularisation: |f| = mu N u / sqrt(u^2 + e^2), u the sliding speed (at
  0.2 m/s and e = 0.01 m/s the axial friction is 0.125 % below Coulomb's);
- the viscous drag of the core's translational damping, c v per metre along the hole (the
  tests use c = 50 N s/m^2 so that the axial waves that the onset of friction sends along the
  string die out in a few seconds; it is 30 kN, 2.4 % of the hook load, on 3 000 m at 0.2 m/s);
- rotating, the lateral balance with the circumferential friction: N = |n| / sqrt(1 + mu_c^2),
  mu_c = mu omega r / sqrt(u^2 + e^2) (the pipe climbs the wall; see test_deviated.py);
- the bit's lumped mass as a point load at the bit (its weight along the hole and its wall
  friction).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import tolerances as tol
from test_deviated import _jwell, _s_well

from uqdrill.params import paper_parameters, soft_string, soft_string_of
from uqdrill.simulation._simulate import RodModel

MU = 0.25
SPEED = 0.2  # m/s
DRAG = 50.0  # N s/m^2: the core's translational damping in these runs
QUIET = {
    "bit_torque": {"a1": 0.0, "a2": 0.0, "a3": 0.0, "a4": 0.0, "a5": 0.0},
    "damping": {"rotational": 0.0, "translational": DRAG},
}


# --- the independent reference ------------------------------------------------------------------


def johancsik(md, tangent, w, r, mu, v, omega, reg, drag, climb, bit_mass, g):
    """Axial force at the surface and surface torque of a uniform soft string moving at ``v``
    (m/s, positive down) and turning at ``omega``, by Johancsik's scalar recurrence on the
    elements between the MDs ``md`` (unit tangents ``tangent`` there), from the bit (a point
    mass) up."""
    inc = np.arccos(np.clip(tangent[:, 2], -1.0, 1.0))
    horizontal = np.hypot(tangent[:, 0], tangent[:, 1])
    azi = np.where(horizontal > 1e-12, np.arctan2(tangent[:, 1], tangent[:, 0]), np.nan)
    # a vertical station has no azimuth: it takes the one of the first inclined station below
    for j in range(len(azi) - 2, -1, -1):
        if np.isnan(azi[j]):
            azi[j] = azi[j + 1]
    azi = np.nan_to_num(azi)
    u = math.hypot(v, omega * r)
    slide = math.sqrt(u * u + reg * reg)
    axial = mu * v / slide  # per unit normal force, pulling up when moving down
    round_ = mu * omega * r / slide
    lateral = math.sqrt(1.0 + round_**2) if climb else 1.0
    # the bit: a point weight on the straight hole at its inclination
    nb = bit_mass * g * math.sin(inc[-1]) / lateral
    f = bit_mass * g * math.cos(inc[-1]) - axial * nb
    m = round_ * r * nb
    for j in range(len(md) - 2, -1, -1):
        dl = md[j + 1] - md[j]
        da = inc[j + 1] - inc[j]
        dp = (azi[j + 1] - azi[j] + math.pi) % (2.0 * math.pi) - math.pi
        a_mean = 0.5 * (inc[j] + inc[j + 1])
        wj = w * dl
        normal = math.hypot(f * dp * math.sin(a_mean), f * da - wj * math.sin(a_mean)) / lateral
        f += wj * math.cos(a_mean) - axial * normal - drag * v * dl
        m += round_ * r * normal
    return f, m


def _string(p):
    s = p.string
    area = math.pi * (s.r_ext**2 - s.r_int**2)
    return s.density * area * s.gravity, s.r_ext


def _library(p, v, omega, climb=True, reg=None, drag=DRAG, md_bit=None):
    """The library's soft string of the core's motion, with the bit's point load, the bit at
    ``md_bit`` (default: the string's length)."""
    w, r = _string(p)
    g = p.string.gravity
    md_bit = p.string.length if md_bit is None else md_bit
    path = p.well.path_beyond(md_bit + 1.0)
    t_bit = path.tangent(md_bit)
    cos_a = float(t_bit[2])
    sin_a = math.sqrt(max(0.0, 1.0 - cos_a**2))
    e = p.borehole.friction_regularisation if reg is None else reg
    slide = math.sqrt(v * v + (omega * r) ** 2 + e * e)
    round_ = MU * omega * r / slide
    nb = p.bit.mass * g * sin_a / (math.sqrt(1.0 + round_**2) if climb else 1.0)
    return soft_string(
        path,
        md_bit=md_bit,
        weight=w,
        friction=MU,
        radius=r,
        mode="moving",
        axial_speed=v,
        rotary_speed=omega,
        regularisation=e,
        drag=drag,
        lateral_friction=climb,
        bit_force=p.bit.mass * g * cos_a - MU * v / slide * nb,
        bit_torque=round_ * r * nb,
    )


def _displaced(p, v, omega, shift, climb=True):
    """Axial force and torque at the string's top and its total wall contact force, the string
    moved ``shift`` (m, positive down) along the hole from where it started: the part above
    the surface (picking up) hangs straight, with its weight and drag; slacking off, the string
    begins at MD ``shift``."""
    w, _ = _string(p)
    ss = _library(p, v, omega, climb=climb, md_bit=p.string.length + shift)
    if shift < 0.0:
        lifted = -shift
        return (
            float(ss.tension[0]) + (w - DRAG * v) * lifted,
            float(ss.torque[0]),
            float(np.sum(ss.normal_force)),
        )
    mid = 0.5 * (ss.md[1:] + ss.md[:-1])
    return (
        float(np.interp(shift, ss.md, ss.tension)),
        float(np.interp(shift, ss.md, ss.torque)),
        float(np.sum(ss.normal_force[mid > shift])),
    )


WELLS = {"J": lambda: _jwell(inc=60.0, friction=MU), "S": lambda: _s_well()}


@pytest.mark.parametrize("well", ["J", "S"])
@pytest.mark.parametrize(
    "v, omega, climb", [(-SPEED, 0.0, False), (SPEED, 0.0, False), (-SPEED, 10.47, True)]
)
def test_the_library_soft_string_matches_johancsiks_scalar_form(well, v, omega, climb):
    """The library's vector form against the scalar form written above, 1 m elements: both are
    first order in the element length with the same leading term, their difference is below
    SOFT_STRING_SCALAR_RTOL (measured 1.4e-7 at most)."""
    p = WELLS[well]().replace(borehole={"wall_friction": MU})
    w, r = _string(p)
    g = p.string.gravity
    reg = p.borehole.friction_regularisation
    lib = _library(p, v, omega, climb=climb)
    tangent = p.well_path().tangent(lib.md)
    ref_f, ref_m = johancsik(lib.md, tangent, w, r, MU, v, omega, reg, DRAG, climb, p.bit.mass, g)
    assert lib.tension[0] == pytest.approx(ref_f, rel=tol.SOFT_STRING_SCALAR_RTOL)
    if omega > 0.0:
        assert lib.torque[0] == pytest.approx(ref_m, rel=tol.SOFT_STRING_SCALAR_RTOL)


def test_moving_without_regularisation_and_drag_is_pick_up_and_slack_off():
    """Mode "moving" at omega = 0, no regularisation and no drag is Johancsik's pick-up and
    slack-off exactly (round-off)."""
    p = _jwell(inc=60.0, friction=MU)
    path = p.well_path()
    for v, mode in ((-SPEED, "pick_up"), (SPEED, "slack_off")):
        kw = {"md_bit": p.string.length, "weight": 262.0, "friction": MU, "radius": 0.0635}
        a = soft_string(path, mode="moving", axial_speed=v, **kw)
        b = soft_string(path, mode=mode, **kw)
        np.testing.assert_allclose(a.tension, b.tension, rtol=tol.SOFT_STRING_EXACT_RTOL)
        np.testing.assert_allclose(a.normal_force, b.normal_force, rtol=tol.SOFT_STRING_EXACT_RTOL)
    with pytest.raises(ValueError, match="sliding direction"):
        soft_string(path, mode="moving", **kw)
    # soft_string_of reads the motion, the regularisation and the drag from the parameters
    q = p.replace(top_drive={"axial_mode": "velocity", "axial_speed": -SPEED})
    w, r = _string(q)
    got = soft_string_of(q, mode="moving", rotary_speed=0.0)
    want = soft_string(
        path,
        md_bit=q.string.length,
        weight=w,
        friction=MU,
        radius=r,
        mode="moving",
        axial_speed=-SPEED,
        regularisation=q.borehole.friction_regularisation,
        drag=q.damping.translational,
    )
    np.testing.assert_allclose(got.tension, want.tension, rtol=tol.SOFT_STRING_EXACT_RTOL)


# --- the parameters ---------------------------------------------------------------------------


def test_the_velocity_mode_is_validated_and_written_to_toml():
    from uqdrill.params import ImplausibleParameterError, from_toml_string, to_toml_string
    from uqdrill.params._model import TopDriveParams

    with pytest.raises(ValueError, match="axial_speed"):
        TopDriveParams(axial_speed=0.2)  # a speed without the velocity mode
    with pytest.raises(ImplausibleParameterError, match="axial_speed"):
        TopDriveParams(axial_mode="velocity", axial_speed=20.0)
    p0 = paper_parameters()
    assert "axial_speed" not in to_toml_string(p0)  # the other modes' text is unchanged
    p = p0.replace(top_drive={"axial_mode": "velocity", "axial_speed": -0.2})
    text = to_toml_string(p)
    assert "axial_speed = -0.2" in text
    assert from_toml_string(text) == p
    q = from_toml_string('[top_drive]\naxial_mode = "velocity"\naxial_speed = "-12 m/min"\n')
    assert q.top_drive.axial_speed == pytest.approx(-0.2, rel=1e-12)


# --- the core ---------------------------------------------------------------------------------


def _run(p, t_end, v):
    model = RodModel(p.replace(numerics={"t_end": t_end}))
    rod = model.core
    rod.rock_depth = rod.rock_depth + 10.0 + abs(v) * t_end  # off bottom all the run
    iterations, residual = rod.relax_static(1e-9, 50)
    assert iterations >= 0 and residual < 1e-9
    assert model.run() == 0
    return model


def test_a_vertical_string_picked_up_hangs_on_its_weight_and_drag():
    """No wall contact: the servo's force (the hook_load channel) is the top drive's and the
    string's weight plus the drag c |v| L, and the top drive moves at the set speed."""
    p = paper_parameters().replace(
        string={"n_elements": 20},
        analysis={"analysis_start": 0.0},
        top_drive={"axial_mode": "velocity", "axial_speed": -SPEED, "kp": 0.0, "ki": 0.0},
        bit={"lateral": "free"},
        **QUIET,
    )
    model = _run(p, 10.0, -SPEED)
    ch = model.channels()
    late = model.t > 5.0
    w, _ = _string(p)
    g = p.string.gravity
    length = p.string.length
    want = (p.top_drive.mass + p.bit.mass) * g + w * length + DRAG * SPEED * length
    hook = float(np.mean(ch["hook_load"][late]))
    assert hook == pytest.approx(want, rel=tol.PICKUP_VERTICAL_RTOL)
    speed = np.polyfit(model.t[late], ch["top_z"][late], 1)[0]
    assert speed == pytest.approx(-SPEED, rel=1e-6)
    assert float(np.max(ch["wall_contact_force"])) == 0.0


CASES = [
    (well, v, rotating)
    for well in ("J", "S")
    for v in (-SPEED, SPEED)
    for rotating in (False, True)
]


@pytest.mark.parametrize("well, v, rotating", CASES)
def test_steady_pick_up_and_slack_off_match_the_soft_string(well, v, rotating):
    """Steady motion at 0.2 m/s up (pick-up) or down (slack-off), not turning (the top drive's
    controller off) or at 100 rpm, off bottom, against the soft string of the same motion
    with the string where it is: moved v t along the hole (17 m on the turning runs' window),
    the part pulled above the surface hanging straight.

    Measured (60 elements), pick-up / slack-off: hook load less the top drive's weight J
    -0.25 / -0.35 % (not turning), -0.07 / +0.04 % (turning), S -0.16 / +0.35 %, -0.02 /
    +0.13 %; wall contact force J -0.85 / +1.39 %, -0.35 / +0.09 %, S -0.76 / -1.15 %, -1.11
    / -1.75 %; torque turning J -0.95 / -0.61 %, S -1.28 / -1.95 % (in pure rotation at v = 0
    -1.56 % J, -1.18 % S). The torque's error is first order in the element length: picking up
    while turning in the J well -0.95, -0.55, -0.32 % on 50, 25, 12.5 m elements (pure
    rotation -1.56, -0.78, -0.43 %), both extrapolating to -0.1 %. Without the string's
    displacement the reference was 0.9 % off in torque and contact force (the 17 m moved out
    of or into the tangent carry w sin(a) of side force each). The torque's change with the
    axial speed is the friction split by the contact point's velocity: picking up at 0.2 m/s
    while turning at 100 rpm (surface speed 0.66 m/s) moves 29 % of the friction to the axis.
    """
    td = {"axial_mode": "velocity", "axial_speed": v}
    if not rotating:
        td |= {"kp": 0.0, "ki": 0.0}  # the top drive is free to turn and nothing turns it
    p = WELLS[well]().replace(top_drive=td, borehole={"wall_friction": MU}, **QUIET)
    t_end = 100.0 if rotating else 30.0
    model = _run(p, t_end, v)
    ch = model.channels()
    late = model.t > (70.0 if rotating else 15.0)
    omega = p.top_drive.omega_target if rotating else 0.0
    shift = v * float(np.mean(model.t[late]))  # where the string is, on the window's average
    ref_hook, ref_torque, ref_contact = _displaced(p, v, omega, shift, climb=rotating)
    g = p.string.gravity
    hook = float(np.mean(ch["hook_load"][late])) - p.top_drive.mass * g
    assert hook == pytest.approx(ref_hook, rel=tol.PICKUP_HOOK_RTOL)
    contact = float(np.mean(ch["wall_contact_force"][late]))
    assert contact == pytest.approx(ref_contact, rel=tol.PICKUP_CONTACT_RTOL)
    # the top drive moves at the set speed
    speed = np.polyfit(model.t[late], ch["top_z"][late], 1)[0]
    assert speed == pytest.approx(v, rel=1e-3)
    if rotating:
        torque = float(np.mean(ch["top_torque"][late]))
        assert torque == pytest.approx(ref_torque, rel=tol.SOFT_STRING_MOVING_TORQUE_RTOL)
        assert float(np.mean(ch["bit_speed"][late])) == pytest.approx(omega, rel=0.01)
    else:
        assert float(np.max(np.abs(ch["bit_speed"]))) < 1e-3
    # the onset of friction's axial waves press the build hardest (measured 0.32 of the
    # clearance at most, J pick-up; the steady contact load q / k is 0.1 of it)
    assert model.core.max_penetration < 0.5 * p.borehole.clearance


def test_the_hook_load_orders_as_the_motion():
    """Pick-up > rotating > slack-off, the rotating hook load between them (soft string)."""
    p = WELLS["J"]().replace(borehole={"wall_friction": MU})
    up = _library(p, -SPEED, 0.0).tension[0]
    down = _library(p, SPEED, 0.0).tension[0]
    turning = _library(p, -1e-9, 10.47).tension[0]
    assert up > turning > down


def test_energy_balance_with_the_height_servo():
    """The servo's force is an external force: its power goes into the external work, and
    kinetic + potential - external work + dissipated stays constant (rho_inf = 1)."""
    p = _jwell(
        n=40,
        friction=0.3,
        numerics={"rho_inf": 1.0, "rho_inf_lateral": 1.0, "dt_max": 5e-3},
        top_drive={"axial_mode": "velocity", "axial_speed": -SPEED},
    )
    model = _run(p, 4.0, -SPEED)
    ch = model.channels()
    balance = (
        ch["kinetic_energy"]
        + ch["potential_energy"]
        - ch["external_work"]
        + ch["dissipated_energy"]
    )
    work = np.max(np.abs(ch["external_work"])) + np.max(ch["dissipated_energy"])
    assert np.max(np.abs(ch["external_work"])) > 1e4  # the servo lifts the string
    assert np.ptp(balance) < tol.ENERGY_BALANCE_RTOL * work
