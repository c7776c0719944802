"""Mission sizing of a circular sun-synchronous mission (MODELS.md section 5).

Delta-V budget (orbit maintenance against drag, inclination maintenance, injection-error
correction, disposal), hydrazine propellant mass by the rocket equation, and tankage volume.
Pure functions over floats in SI units; :class:`MissionParameters` holds every constant of
section 5 with the spec's default so that each is a setting.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

from models.atmosphere import density
from models.constants import G0, MU_EARTH, OMEGA_EARTH, R_EARTH, SECONDS_PER_YEAR


@dataclass(frozen=True)
class MissionParameters:
    """Constants of the sizing model, each with the default of MODELS.md section 5."""

    drag_coefficient: float = 2.2
    specific_impulse_s: float = 200.0  # hydrazine monopropellant
    ground_track_tolerance_km: float = 0.7  # E_0, at the equator
    inclination_drift_deg_per_year: float = 0.05  # Delta_i_sec
    injection_altitude_error_km: float = 35.0  # Delta_a_inj
    injection_inclination_error_deg: float = 0.2  # Delta_i_inj
    disposal_altitude_km: float = 600.0  # natural decay within 25 years from there
    pressurant_factor: float = 1.4  # K1
    propellant_density_kg_m3: float = 1020.0  # hydrazine
    standard_gravity_m_s2: float = G0


@dataclass(frozen=True)
class MissionBudget:
    decay_m_s: float
    inclination_m_s: float
    injection_m_s: float
    disposal_m_s: float
    propellant_mass_kg: float
    tank_volume_m3: float
    # intermediate figures, reported so that a user can check the budget by hand
    atmospheric_density_kg_m3: float
    orbital_period_s: float
    orbital_speed_m_s: float
    decay_per_orbit_m: float
    orbits_to_tolerance: float
    manoeuvre_interval_s: float
    manoeuvre_count: int
    decay_delta_v_per_manoeuvre_m_s: float

    @property
    def total_m_s(self) -> float:
        return self.decay_m_s + self.inclination_m_s + self.injection_m_s + self.disposal_m_s

    def to_dict(self) -> dict:
        return asdict(self) | {"total_m_s": self.total_m_s}


#: Altitude (km) below which an orbit is re-entering: the orbit maintenance of section 5 must
#: raise the orbit before it decays this far (the re-entry interface is about 120 km; the
#: demise model's break-up default is 78 km).
REENTRY_ALTITUDE_KM = 100.0


class OrbitNotMaintainable(ValueError):
    """Between two manoeuvres the orbit would decay into the atmosphere: the mission as given
    cannot be flown, and the sizing of section 5 has no answer."""


def circular_speed(radius_m: float, mu: float = MU_EARTH) -> float:
    return math.sqrt(mu / radius_m)


def hohmann_burns(r1_m: float, r2_m: float, mu: float = MU_EARTH) -> tuple[float, float]:
    """Magnitudes of the two burns of a Hohmann transfer between circular orbits r1 -> r2.

    Vallado, Fundamentals of Astrodynamics, 4th ed., algorithm 36; MODELS.md section 5.
    Works both ways (r2 < r1 gives the two retro-burns' magnitudes).
    """
    s = r1_m + r2_m
    dv1 = circular_speed(r1_m, mu) * (math.sqrt(2.0 * r2_m / s) - 1.0)
    dv2 = circular_speed(r2_m, mu) * (1.0 - math.sqrt(2.0 * r1_m / s))
    return abs(dv1), abs(dv2)


def hohmann_delta_v(r1_m: float, r2_m: float, mu: float = MU_EARTH) -> float:
    return sum(hohmann_burns(r1_m, r2_m, mu))


def hohmann_with_plane_change(r1_m: float, r2_m: float, delta_i_rad: float,
                              mu: float = MU_EARTH) -> float:
    """Hohmann transfer r1 -> r2 with the plane change combined into the second burn.

    Delta_V_2 = sqrt(v_t^2 + v_c2^2 - 2 v_t v_c2 cos(Delta_i)), v_t the transfer-orbit speed at
    r2 (vis-viva), v_c2 the circular speed at r2 (MODELS.md section 5, injection errors).
    """
    a_t = 0.5 * (r1_m + r2_m)
    v_c1 = circular_speed(r1_m, mu)
    v_c2 = circular_speed(r2_m, mu)
    v_t1 = math.sqrt(mu * (2.0 / r1_m - 1.0 / a_t))
    v_t2 = math.sqrt(mu * (2.0 / r2_m - 1.0 / a_t))
    dv1 = abs(v_t1 - v_c1)
    dv2 = math.sqrt(v_t2**2 + v_c2**2 - 2.0 * v_t2 * v_c2 * math.cos(delta_i_rad))
    return dv1 + dv2


def propellant_mass(spacecraft_mass_kg: float, delta_v_m_s: float, specific_impulse_s: float,
                    standard_gravity_m_s2: float = G0) -> float:
    """m_f = m_s (1 - exp(-Delta_V / (g0 I_sp))) (Tsiolkovsky; MODELS.md section 5)."""
    return spacecraft_mass_kg * -math.expm1(-delta_v_m_s / (standard_gravity_m_s2 * specific_impulse_s))


def mission_budget(spacecraft_mass_kg: float, cross_section_m2: float, altitude_km: float,
                   lifetime_years: float,
                   params: MissionParameters = MissionParameters()) -> MissionBudget:
    """Delta-V budget, propellant mass and tankage volume of a circular SSO mission.

    The orbit inclination does not enter the formulas of section 5 (the mission is
    sun-synchronous by assumption); it is carried by the caller for the record. Raises
    :class:`OrbitNotMaintainable` when the orbit would decay below
    :data:`REENTRY_ALTITUDE_KM` between two manoeuvres.
    """
    a0 = R_EARTH + altitude_km * 1e3
    mu = MU_EARTH
    rho = density(altitude_km * 1e3)
    v_s = circular_speed(a0)
    period = 2.0 * math.pi * math.sqrt(a0**3 / mu)
    t_mission = lifetime_years * SECONDS_PER_YEAR

    # Orbit maintenance against drag (ground-track control)
    ballistic = cross_section_m2 * params.drag_coefficient / spacecraft_mass_kg
    delta_a = -2.0 * math.pi * rho * ballistic * a0**2  # per orbit
    delta_tau = 3.0 * math.pi / v_s * delta_a  # per orbit
    delta_lambda = 2.0 * params.ground_track_tolerance_km * 1e3 / R_EARTH
    delta_t0 = delta_lambda / OMEGA_EARTH
    if delta_a < 0.0:
        k = math.sqrt(2.0 * delta_t0 / abs(delta_tau))
        decay_per_manoeuvre = 2.0 * k * abs(delta_a)
        interval = 2.0 * k * period  # note: 2k orbital periods, not 2k |delta_tau|
        if not a0 - decay_per_manoeuvre >= R_EARTH + REENTRY_ALTITUDE_KM * 1e3:  # NaN too
            raise OrbitNotMaintainable(
                f"the orbit decays by {decay_per_manoeuvre / 1e3:.4g} km between manoeuvres, "
                f"below {REENTRY_ALTITUDE_KM:g} km from {altitude_km:g} km: the ballistic "
                f"coefficient S C_D / m = {ballistic:.4g} m^2/kg is too large for this altitude "
                "(or the ground-track tolerance too wide)")
        count = math.floor(t_mission / interval)
        dv_each = hohmann_delta_v(a0 - decay_per_manoeuvre, a0)
    else:  # no atmosphere to speak of: nothing to compensate
        k, interval, count, dv_each = math.inf, math.inf, 0, 0.0
    dv_decay = count * dv_each

    # Inclination maintenance: 2 V_s sin(Delta_i_sec / 2) per year
    dv_inc = (2.0 * v_s * math.sin(math.radians(params.inclination_drift_deg_per_year) / 2.0)
              * lifetime_years)

    # Injection errors: Hohmann from a0 - Delta_a_inj with the plane change in the second burn
    dv_inj = hohmann_with_plane_change(a0 - params.injection_altitude_error_km * 1e3, a0,
                                       math.radians(params.injection_inclination_error_deg))

    # Disposal to the 25-year decay orbit; none needed when already at or below it
    r_disposal = R_EARTH + params.disposal_altitude_km * 1e3
    dv_disp = hohmann_delta_v(a0, r_disposal) if r_disposal < a0 else 0.0

    total = dv_decay + dv_inc + dv_inj + dv_disp
    m_f = propellant_mass(spacecraft_mass_kg, total, params.specific_impulse_s,
                          params.standard_gravity_m_s2)
    volume = params.pressurant_factor * m_f / params.propellant_density_kg_m3
    return MissionBudget(
        decay_m_s=dv_decay, inclination_m_s=dv_inc, injection_m_s=dv_inj, disposal_m_s=dv_disp,
        propellant_mass_kg=m_f, tank_volume_m3=volume, atmospheric_density_kg_m3=rho,
        orbital_period_s=period, orbital_speed_m_s=v_s, decay_per_orbit_m=abs(delta_a),
        orbits_to_tolerance=k, manoeuvre_interval_s=interval, manoeuvre_count=count,
        decay_delta_v_per_manoeuvre_m_s=dv_each,
    )


def cube_side_m(spacecraft_mass_kg: float, mean_density_kg_m3: float = 100.0) -> float:
    """Side of the cube model of a spacecraft, L = (m_s / rho_s)^(1/3) (MODELS.md 6.1)."""
    return (spacecraft_mass_kg / mean_density_kg_m3) ** (1.0 / 3.0)
