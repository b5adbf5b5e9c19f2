#!/usr/bin/env python3
"""Independent climb simulator for a blind check of ste_gap.

Simulates climbs of jet airliners from 1,300 ft to 11,600 ft pressure altitude with OpenAP's thrust,
drag and fuel-flow models and a point-mass energy equation integrated here, adds one effect that the
base kinematic model leaves out (or none), and writes what an ADS-B network would have recorded: one
CSV per flight in the traffic / OpenSky layout, plus truth.json with everything that was drawn.

The generator shares no code with ste_sim; its choices (speed schedule, effect forms, observation
model) are its own and are described in README.md next to this file.

    simulate.py --effect bank --type A320 --flights 6 --seed 17 --out DIR [--twin]

--twin writes the same set (same masses, schedules, noise draws and update times) without the effect.
"""

import argparse
import datetime as dt
import json
import math
import os
import sys
import warnings
from dataclasses import dataclass, field

import numpy as np

warnings.filterwarnings("ignore", category=UserWarning)  # openap warns once per polar lookup

import openap  # noqa: E402
from openap import aero, prop  # noqa: E402

EFFECTS = ("none", "wind", "temperature", "derate", "thrust", "bank", "config", "fuelburn", "lag",
           "compressibility")
# Types OpenAP has both an aircraft file and a drag polar for (the drag polar is the truth here).
TYPES = ("A319", "A320", "A321", "A332", "A333", "B737", "B738", "B739", "B744", "B772", "B77W", "B788",
         "E190")

G0 = aero.g0
R_AIR = aero.R
KT = aero.kts
FT = aero.ft
FPM = aero.fpm
H10 = 10000.0 * FT  # [m] the altitude the profiles are scaled to

DT = 0.5                 # [s] integration step
WAVE_DRAG_COEFFICIENT = 20.0  # Lock's form of the compressibility effect: dC_D = 20 (M - M_cr)^4
H_START_FT = 1300.0      # first simulated altitude: rows start below the 3,000 ft window floor
H_END_FT = 11600.0       # last simulated altitude: rows end above the 10,000 ft ceiling
T_MAX = 3600.0           # [s] longest climb; message times and noise are drawn over this span
T_OUT0 = 8.0             # [s] first output time: leaves room for the largest stream lag
MAX_STALE = 15.0         # [s] a stream older than this is written as empty fields

# Keys of the independent random streams (numpy SeedSequence spawn keys). Each purpose has its own
# stream, so a twin (no effect) draws exactly the numbers the effect set draws for everything else.
K_SET, K_PLAN, K_OBS, K_EFFECT_SET, K_EFFECT_FLIGHT = 1, 2, 3, 4, 5


def stream(seed, *key):
    return np.random.default_rng(np.random.SeedSequence(entropy=seed, spawn_key=tuple(key)))


def u(rng, lo, hi):
    return float(rng.uniform(lo, hi))


# ---------------------------------------------------------------------------------------------------
# Per-flight plan (independent of the effect)
# ---------------------------------------------------------------------------------------------------

@dataclass
class FlightPlan:
    index: int
    mass_kg: float
    cas_climb_kt: float
    low_start: bool          # holds a lower CAS first, then accelerates to the climb CAS
    cas_start_kt: float
    h_acc1_ft: float         # altitude where the initial acceleration starts (low start only)
    split1: float            # share of the excess power that goes into that acceleration
    accel_near_10k: bool     # starts the acceleration to the high CAS inside the window
    h_acc2_ft: float
    cas_high_kt: float
    split2: float
    tau_onset_s: float       # how fast the pitch-over into an acceleration happens
    capture_kt: float        # CAS error over which the acceleration fades out near its target
    course_deg: float
    lat0: float
    lon0: float
    start: dt.datetime
    icao24: str
    callsign: str

    def schedule(self):
        """CAS targets as (trigger pressure altitude [ft], CAS [kt], power split)."""
        legs = [(-1e9, self.cas_start_kt, self.split1)]
        if self.low_start:
            legs.append((self.h_acc1_ft, self.cas_climb_kt, self.split1))
        legs.append((self.h_acc2_ft, self.cas_high_kt, self.split2))
        return legs


def clean_min_cas_kt(ac):
    """CAS [kt] at which the clean wing carries MTOW at C_L 0.8 at 3,000 ft: the slowest start
    speed of a clean climb (ste_gap leaves out points beyond C_L 0.9 at MTOW as flaps-out)."""
    rho = aero.density(3000 * FT)
    v_tas = math.sqrt(2 * ac.mtow * G0 / (rho * ac.S * 0.8))
    return float(aero.tas2cas(v_tas, 3000 * FT)) / KT


def draw_plans(seed, n, ac):
    set_rng = stream(seed, K_SET)
    day = dt.datetime(2019, 1, 1, tzinfo=dt.timezone.utc) + dt.timedelta(days=int(set_rng.integers(0, 5 * 365)))
    t0 = day + dt.timedelta(seconds=int(set_rng.integers(5 * 3600, 20 * 3600)))
    airline = "".join(chr(ord("A") + int(c)) for c in set_rng.integers(0, 26, size=3))
    lat_airport, lon_airport = u(set_rng, 38.0, 58.0), u(set_rng, -8.0, 20.0)
    v_min = clean_min_cas_kt(ac)
    plans, start = [], t0
    for i in range(n):
        r = stream(seed, K_PLAN, i)
        m_lo = ac.oew + 0.30 * (ac.mtow - ac.oew)
        mass = u(r, m_lo, 0.95 * ac.mtow)
        cas = u(r, 240.0, 265.0)
        low_start = bool(r.uniform() < 0.5) and v_min < cas - 12.0
        cas_start = u(r, max(v_min, cas - 40.0), cas - 10.0) if low_start else cas
        h_acc1 = u(r, 2000.0, 5000.0)
        split1 = u(r, 0.35, 0.70)
        near10 = bool(r.uniform() < 0.4)
        h_acc2 = u(r, 8000.0, 9700.0) if near10 else u(r, 10050.0, 10600.0)
        cas_high = u(r, 280.0, 310.0)
        split2 = u(r, 0.35, 0.70)
        tau = u(r, 3.0, 8.0)
        capture = u(r, 4.0, 8.0)
        course = u(r, 0.0, 360.0)
        lat0 = lat_airport + u(r, -0.1, 0.1)
        lon0 = lon_airport + u(r, -0.1, 0.1)
        start = start + dt.timedelta(seconds=int(r.integers(15 * 60, 45 * 60)))
        icao = f"{int(r.integers(0x300000, 0x4fffff)):06x}"
        callsign = f"{airline}{int(r.integers(10, 9999))}"
        plans.append(FlightPlan(i, mass, cas, low_start, cas_start, h_acc1, split1, near10, h_acc2,
                                cas_high, split2, tau, capture, course, lat0, lon0, start, icao, callsign))
    # A repeated address would make ste_gap take two flights for one climb given twice.
    seen = set()
    for p in plans:
        while p.icao24 in seen:
            p.icao24 = f"{(int(p.icao24, 16) + 1) % 0xffffff:06x}"
        seen.add(p.icao24)
    return plans


# ---------------------------------------------------------------------------------------------------
# Effects: set-level magnitude and per-flight parameters, drawn from their own streams
# ---------------------------------------------------------------------------------------------------

def within_openap_dT(d0, lapse):
    """The sea-level ISA deviation d0 [K] moved inside the range OpenAP's thrust model keeps to
    ([-25, 15] K, clipped inside it) over the climb, given the lapse [K per 10,000 ft]."""
    return min(max(d0, -25.0 - min(lapse, 0.0) * 1.2), 15.0 - max(lapse, 0.0) * 1.2)


def wave_drag_form(coefficient):
    return f"dC_D = {coefficient:g} (M - M_cr)^4, M_cr = M0 - 0.08 (C_L - 0.5)"


def draw_effect(effect, seed, plans, ac):
    """Return (set-level parameters, per-flight parameters) of the effect."""
    eid = EFFECTS.index(effect)
    rs = stream(seed, K_EFFECT_SET, eid)
    rf = [stream(seed, K_EFFECT_FLIGHT, eid, p.index) for p in plans]
    n = len(plans)
    if effect == "none":
        return {}, [{} for _ in range(n)]
    if effect == "wind":
        scale = u(rs, 10.0, 30.0)
        per = []
        for r in rf:
            top = scale * u(r, 0.75, 1.25)
            per.append({"speed_10000ft_mps": top, "speed_surface_mps": top * u(r, 0.2, 0.5),
                        "roughness_height_m": u(r, 200.0, 800.0),
                        "from_10000ft_deg": u(r, 0.0, 360.0), "veer_deg": u(r, 15.0, 60.0)})
        return {"speed_scale_mps": scale, "profile": "log", "shear_inertia": True}, per
    if effect == "temperature":
        mean = u(rs, 8.0, 15.0) * (1 if rs.uniform() < 0.5 else -1)
        per = []
        for r in rf:
            lapse = u(r, -4.0, 4.0)                      # [K per 10,000 ft] on top of the ISA lapse
            d0 = within_openap_dT(mean + float(r.normal(0.0, 3.0)), lapse)
            per.append({"dT_sea_level_K": d0, "dT_per_10000ft_K": lapse})
        return {"mean_dT_K": mean}, per
    if effect == "derate":
        return {}, [{"thrust_factor": u(r, 0.80, 0.92)} for r in rf]
    if effect == "thrust":
        level = u(rs, 1.10, 1.20)
        return {"thrust_level": level}, [{"thrust_factor": level} for _ in rf]
    if effect == "bank":
        bank_max = u(rs, 15.0, 30.0)
        per = []
        for r in rf:
            turns = []
            k = int(r.integers(1, 4))
            for j in range(k):
                turns.append({"bank_deg": u(r, 10.0, bank_max), "duration_s": u(r, 30.0, 150.0),
                              "direction": 1 if r.uniform() < 0.5 else -1, "roll_rate_dps": u(r, 3.0, 5.0),
                              "gap_before_s": u(r, 15.0, 60.0)})
            per.append({"first_turn_ft": u(r, 2500.0, 6000.0), "turns": turns})
        return {"bank_max_deg": bank_max}, per
    if effect == "config":
        flap = u(rs, 20.0, 40.0)
        per = []
        for p, r in zip(plans, rf):
            at_accel = p.low_start and r.uniform() < 0.5
            h = p.h_acc1_ft if at_accel else u(r, 3000.0, 6000.0)
            per.append({"flap_deg": flap * u(r, 0.9, 1.1), "retract_ft": h,
                        "retract_trigger": "initial acceleration" if at_accel else "altitude",
                        "retract_duration_s": u(r, 10.0, 20.0)})
        return {"flap_deg": flap}, per
    if effect == "fuelburn":
        factor = u(rs, 1.0, 2.0)
        return {"fuel_flow_factor": factor}, [{"fuel_flow_factor": factor} for _ in rf]
    if effect == "lag":
        which = "altitude" if rs.uniform() < 0.5 else "velocity"
        lag = u(rs, 2.0, 6.0)
        desc = ("altitude and vertical rate late against groundspeed and track" if which == "altitude"
                else "velocity message (groundspeed, track, vertical rate) late against altitude")
        return {"delayed": which, "lag_s": lag, "what": desc}, [{"lag_s": lag} for _ in rf]
    if effect == "compressibility":
        m0 = u(rs, 0.40, 0.58)
        return {"critical_mach_at_cl_0.5": m0, "critical_mach_per_cl": -0.08,
                "form": wave_drag_form(WAVE_DRAG_COEFFICIENT)}, [{} for _ in rf]
    raise ValueError(effect)


def strengthen(effect, eff_set, per, k):
    """The effect with its departure from no effect scaled by k (1: as drawn). The draws are the same
    at every k, so a set at k = 2 is the same flights with the effect twice as large: a wind, ISA
    deviation, lag, flap angle or bank angle times k (bank at most 45 deg, flaps at most 40 deg), a
    thrust or fuel-flow factor's departure from 1 times k (a derate's factor at least 0.5), and the
    wave drag's coefficient times k."""
    if k == 1.0:
        return eff_set, per
    eff_set = dict(eff_set, strength=k)
    if effect == "wind":
        eff_set["speed_scale_mps"] *= k
        per = [dict(p, speed_10000ft_mps=p["speed_10000ft_mps"] * k, speed_surface_mps=p["speed_surface_mps"] * k)
               for p in per]
    elif effect == "temperature":
        eff_set["mean_dT_K"] *= k
        out = []
        for p in per:
            lapse = p["dT_per_10000ft_K"] * k
            out.append({"dT_sea_level_K": within_openap_dT(p["dT_sea_level_K"] * k, lapse),
                        "dT_per_10000ft_K": lapse})
        per = out
    elif effect == "derate":
        per = [{"thrust_factor": max(0.5, 1.0 - (1.0 - p["thrust_factor"]) * k)} for p in per]
    elif effect == "thrust":
        eff_set["thrust_level"] = 1.0 + (eff_set["thrust_level"] - 1.0) * k
        per = [{"thrust_factor": eff_set["thrust_level"]} for _ in per]
    elif effect == "bank":
        eff_set["bank_max_deg"] = min(45.0, eff_set["bank_max_deg"] * k)
        per = [dict(p, turns=[dict(t, bank_deg=min(45.0, t["bank_deg"] * k)) for t in p["turns"]]) for p in per]
    elif effect == "config":
        eff_set["flap_deg"] = min(40.0, eff_set["flap_deg"] * k)
        per = [dict(p, flap_deg=min(40.0, p["flap_deg"] * k)) for p in per]
    elif effect == "fuelburn":
        eff_set["fuel_flow_factor"] = 1.0 + (eff_set["fuel_flow_factor"] - 1.0) * k
        per = [{"fuel_flow_factor": eff_set["fuel_flow_factor"]} for _ in per]
    elif effect == "lag":
        eff_set["lag_s"] *= k
        per = [{"lag_s": eff_set["lag_s"]} for _ in per]
    elif effect == "compressibility":
        eff_set["wave_drag_coefficient"] = WAVE_DRAG_COEFFICIENT * k
        eff_set["form"] = wave_drag_form(WAVE_DRAG_COEFFICIENT * k)
    return eff_set, per


# ---------------------------------------------------------------------------------------------------
# Physics
# ---------------------------------------------------------------------------------------------------

class Airframe:
    """OpenAP's models of one type."""

    def __init__(self, typecode):
        self.typecode = typecode
        self.thrust = openap.Thrust(typecode)
        self.drag = openap.Drag(typecode)
        self.fuel = openap.FuelFlow(typecode)
        a = prop.aircraft(typecode)
        self.S = float(a["wing"]["area"])
        self.span = float(a["wing"]["span"])
        self.mtow = float(a["limits"]["MTOW"])
        self.oew = float(a["limits"]["OEW"])
        self.engine = a["engine"]["default"]
        self.cd0 = float(self.drag.polar["clean"]["cd0"])
        self.k = float(self.drag.polar["clean"]["k"])
        self.e = float(self.drag.polar["clean"].get("e", float("nan")))


# OpenAP's troposphere density: rho0 (T / T0)^4.2568..., T = T0 + beta h (aero.atmos with dT = 0).
_RHO_EXP = 4.256848030018761


def density_altitude(rho):
    """ISA altitude [m] whose OpenAP density is rho: lets OpenAP's drag see the true density."""
    t = aero.T0 * (rho / aero.rho0) ** (1.0 / _RHO_EXP)
    return (t - aero.T0) / aero.beta


class Air:
    """Temperature and wind the flight meets, as functions of pressure altitude hp [m]."""

    def __init__(self, temperature=None, wind=None):
        self.d0 = temperature["dT_sea_level_K"] if temperature else 0.0
        self.d1 = temperature["dT_per_10000ft_K"] if temperature else 0.0
        self.wind = wind

    def dT(self, hp):
        return self.d0 + self.d1 * hp / H10

    def state(self, hp):
        """(ISA temperature, true temperature, pressure, density) at pressure altitude hp."""
        t_isa = float(aero.temperature(hp))
        p = float(aero.pressure(hp))
        t = t_isa + self.dT(hp)
        return t_isa, t, p, p / (R_AIR * t)

    def wind_en(self, hp):
        """Wind vector (east, north) [m/s] the air moves towards."""
        w = self.wind
        if not w:
            return 0.0, 0.0
        hpos = max(hp, 0.0)
        z0 = w["roughness_height_m"]
        frac = math.log1p(hpos / z0) / math.log1p(H10 / z0)
        speed = w["speed_surface_mps"] + (w["speed_10000ft_mps"] - w["speed_surface_mps"]) * frac
        # The wind veers (turns clockwise) with height: it comes from veer_deg further left below.
        frm = math.radians(w["from_10000ft_deg"] - w["veer_deg"] * (1.0 - hp / H10))
        return -speed * math.sin(frm), -speed * math.cos(frm)

    def tas(self, cas, hp):
        """TAS [m/s] at CAS [m/s]: the Mach of a CAS depends on the pressure only, so the TAS is the
        ISA one scaled by the speed of sound, sqrt(T / T_ISA)."""
        t_isa, t, _, _ = self.state(hp)
        return float(aero.cas2tas(cas, hp)) * math.sqrt(t / t_isa)

    def cas(self, tas, hp):
        t_isa, t, _, _ = self.state(hp)
        return float(aero.tas2cas(tas / math.sqrt(t / t_isa), hp))


@dataclass
class Context:
    """What one flight's dynamics depend on besides its state."""
    ac: Airframe
    air: Air
    legs: list
    tau_onset: float
    capture: float
    thrust_factor: float = 1.0
    fuel_factor: float = 0.0          # 0: constant mass
    mcrit0: float = None              # compressibility: M_cr at C_L 0.5, None: no wave drag
    wave_coefficient: float = WAVE_DRAG_COEFFICIENT  # compressibility: dC_D = coefficient (M - M_cr)^4
    flap: dict = None                 # config effect
    turns: dict = None                # bank effect
    # event state, updated between steps
    leg: int = 0
    t_retract: float = None
    turn_starts: list = field(default_factory=list)
    vs_guess: float = 0.0             # last geometric climb rate [m/s], start of the fixed point

    def bank(self, t):
        """Bank angle [rad] at time t (signed: + right turn) from the turns started so far."""
        if not self.turns:
            return 0.0
        for start, turn in zip(self.turn_starts, self.turns["turns"]):
            phi, rate, hold = turn["bank_deg"], turn["roll_rate_dps"], turn["duration_s"]
            ramp = phi / rate
            x = t - start
            if 0.0 <= x <= hold + 2 * ramp:
                b = min(x / ramp, 1.0, (hold + 2 * ramp - x) / ramp) * phi
                return math.radians(b) * turn["direction"]
        return 0.0

    def turn_end(self, j):
        turn = self.turns["turns"][j]
        return self.turn_starts[j] + turn["duration_s"] + 2 * turn["bank_deg"] / turn["roll_rate_dps"]

    def flap_deg(self, t):
        if not self.flap:
            return 0.0
        if self.t_retract is None or t < self.t_retract:
            return self.flap["flap_deg"]
        x = (t - self.t_retract) / self.flap["retract_duration_s"]
        return self.flap["flap_deg"] * max(0.0, 1.0 - x)


# state vector: pressure altitude [m], TAS [m/s], mass [kg], east [m], north [m], course [rad],
# acceleration onset [0-1], geometric altitude [m]
HP, V, M, E, N, CHI, ON, HG = range(8)


def forces(ctx, t, y, vs_geo):
    """Thrust, drag and air data at state y with geometric climb rate vs_geo [m/s]."""
    hp, v, m = y[HP], y[V], y[M]
    air, ac = ctx.air, ctx.ac
    t_isa, temp, p, rho = air.state(hp)
    theta = temp / t_isa
    vs_baro = vs_geo / theta
    phi = ctx.bank(t)
    n_load = 1.0 / math.cos(phi)
    dT = air.dT(hp)
    thrust = ctx.thrust_factor * float(ac.thrust.climb(v / KT, hp / FT, vs_baro / FPM, dT=dT))
    h_rho_ft = density_altitude(rho) / FT
    flap = ctx.flap_deg(t)
    # OpenAP's drag takes the load factor through the mass (lift = n m g cos(gamma)).
    if flap > 0.0:
        drag = float(ac.drag.nonclean(m * n_load, v / KT, h_rho_ft, flap, vs_geo / FPM, landing_gear=False))
    else:
        drag = float(ac.drag.clean(m * n_load, v / KT, h_rho_ft, vs_geo / FPM))
    qs = 0.5 * rho * v * v * ac.S
    cos_g = math.sqrt(max(1.0 - (vs_geo / v) ** 2, 0.0))
    cl = n_load * m * G0 * cos_g / qs
    mach = v / math.sqrt(aero.gamma * R_AIR * temp)
    wave = 0.0
    if ctx.mcrit0 is not None:
        mcr = ctx.mcrit0 - 0.08 * (cl - 0.5)
        if mach > mcr:
            wave = ctx.wave_coefficient * (mach - mcr) ** 4 * qs
    return dict(thrust=thrust, drag=drag + wave, wave=wave, theta=theta, temp=temp, rho=rho, phi=phi,
                cl=cl, mach=mach, cos_g=cos_g, flap=flap, dT=dT)


def derivatives(ctx, t, y):
    hp, v, m, chi = y[HP], y[V], y[M], y[CHI]
    air = ctx.air
    _, target_kt, split = ctx.legs[ctx.leg]
    cas = air.cas(v, hp)
    # TAS change per metre of pressure altitude at constant CAS (includes the temperature profile)
    dh = 10.0
    vp = (air.tas(cas, hp + dh) - air.tas(cas, hp - dh)) / (2 * dh)
    # along-course wind and its change per metre of pressure altitude
    s_c, c_c = math.sin(chi), math.cos(chi)
    we, wn = air.wind_en(hp)
    w_along = we * s_c + wn * c_c
    w_cross = we * c_c - wn * s_c
    if air.wind:
        we1, wn1 = air.wind_en(hp + dh)
        we0, wn0 = air.wind_en(hp - dh)
        wp = ((we1 - we0) * s_c + (wn1 - wn0) * c_c) / (2 * dh)
    else:
        wp = 0.0
    # Guidance: the share s of the excess power that goes into speed. s_hold keeps the CAS constant;
    # towards a higher target s rises to the flight's split, with a pitch-over onset and a capture
    # that fades it out over the last few knots (a slight overspeed is flown off).
    act = y[ON] * min(max((target_kt - cas / KT) / ctx.capture, -0.3), 1.0)
    vs = ctx.vs_guess
    for _ in range(2):  # thrust and drag depend on the climb rate: a short fixed point
        f = forces(ctx, t, y, vs)
        theta = f["theta"]
        s_hold = v * vp / (v * vp + G0 * theta)
        s = s_hold + act * (split - s_hold)
        p_air = (f["thrust"] - f["drag"]) * v
        # m V dV/dt = s (P - m V cos(g) W' dhp/dt), m g theta dhp/dt = (1 - s) (same); W' = shear
        hp_dot = (1.0 - s) * p_air / (m * (G0 * theta + (1.0 - s) * v * f["cos_g"] * wp))
        vs = theta * hp_dot
    v_dot = s / (1.0 - s) * G0 * theta * hp_dot / v
    vh = v * f["cos_g"]
    gs = w_along + math.sqrt(max(vh * vh - w_cross * w_cross, 0.0))
    chi_dot = G0 * math.tan(f["phi"]) / vh
    m_dot = -ctx.fuel_factor * float(ctx.ac.fuel.at_thrust(f["thrust"])) if ctx.fuel_factor else 0.0
    on_dot = (1.0 - y[ON]) / ctx.tau_onset
    dy = np.array([hp_dot, v_dot, m_dot, gs * s_c, gs * c_c, chi_dot, on_dot, vs])
    aux = dict(f, cas=cas, gs=gs, w_along=w_along, w_cross=w_cross, wind_e=we, wind_n=wn, shear=wp,
               vs_geo=vs, vs_baro=hp_dot, v_dot=v_dot, split=s, fuel_flow=-m_dot)
    return dy, aux


def events(ctx, t, y, plan_flap_trigger):
    """Discrete changes between steps: the next CAS target, a turn, the flap retraction."""
    hp_ft = y[HP] / FT
    while ctx.leg + 1 < len(ctx.legs) and hp_ft >= ctx.legs[ctx.leg + 1][0]:
        ctx.leg += 1
        y[ON] = 0.0  # a new acceleration starts with a pitch-over
    if ctx.flap and ctx.t_retract is None and hp_ft >= plan_flap_trigger:
        ctx.t_retract = t
    if ctx.turns:
        j = len(ctx.turn_starts)
        turns = ctx.turns["turns"]
        if j < len(turns):
            if j == 0 and hp_ft >= ctx.turns["first_turn_ft"]:
                ctx.turn_starts.append(t)
            elif j > 0 and t >= ctx.turn_end(j - 1) + turns[j]["gap_before_s"]:
                ctx.turn_starts.append(t)


AUX_KEYS = ("cas", "mach", "thrust", "drag", "wave", "theta", "temp", "rho", "phi", "cl", "flap", "dT", "gs",
            "w_along", "w_cross", "wind_e", "wind_n", "shear", "vs_geo", "vs_baro", "v_dot", "split",
            "fuel_flow")


def simulate_flight(ac, plan, effect, eff_set, eff_flight, apply_effect):
    """Integrate one climb; returns a dict of arrays on the DT grid (SI units)."""
    on = apply_effect and effect != "none"
    air = Air(temperature=eff_flight if on and effect == "temperature" else None,
              wind=eff_flight if on and effect == "wind" else None)
    ctx = Context(ac=ac, air=air, legs=plan.schedule(), tau_onset=plan.tau_onset_s, capture=plan.capture_kt)
    if on and effect in ("derate", "thrust"):
        ctx.thrust_factor = eff_flight["thrust_factor"]
    if on and effect == "fuelburn":
        ctx.fuel_factor = eff_flight["fuel_flow_factor"]
    if on and effect == "compressibility":
        ctx.mcrit0 = eff_set["critical_mach_at_cl_0.5"]
        ctx.wave_coefficient = eff_set.get("wave_drag_coefficient", WAVE_DRAG_COEFFICIENT)
    flap_trigger = math.inf
    if on and effect == "config":
        ctx.flap = eff_flight
        flap_trigger = eff_flight["retract_ft"]
    if on and effect == "bank":
        ctx.turns = eff_flight
    hp0 = H_START_FT * FT
    y = np.array([hp0, air.tas(plan.cas_start_kt * KT, hp0), plan.mass_kg, 0.0, 0.0,
                  math.radians(plan.course_deg), 1.0, hp0])
    t = 0.0
    rows, auxs = [], []
    # a first guess of the climb rate for the fixed point
    ctx.vs_guess = 10.0
    while True:
        events(ctx, t, y, flap_trigger)
        k1, aux = derivatives(ctx, t, y)
        ctx.vs_guess = aux["vs_geo"]
        rows.append(np.concatenate([[t], y]))
        auxs.append([aux[k] for k in AUX_KEYS])
        if y[HP] >= H_END_FT * FT:
            break
        if t >= T_MAX:
            raise RuntimeError(f"flight {plan.index}: {ac.typecode} did not reach {H_END_FT:.0f} ft in "
                               f"{T_MAX:.0f} s (mass {plan.mass_kg:.0f} kg); the climb is too weak")
        # Heun's method (second order): the controls change only at the events between steps
        y1 = y + DT * k1
        k2, _ = derivatives(ctx, t + DT, y1)
        y = y + 0.5 * DT * (k1 + k2)
        y[ON] = min(y[ON], 1.0)
        t += DT
    rows = np.array(rows)
    auxs = np.array(auxs)
    out = {"t": rows[:, 0], "hp": rows[:, 1 + HP], "tas": rows[:, 1 + V], "mass": rows[:, 1 + M],
           "east": rows[:, 1 + E], "north": rows[:, 1 + N], "course": rows[:, 1 + CHI], "h_geo": rows[:, 1 + HG]}
    for j, k in enumerate(AUX_KEYS):
        out[k] = auxs[:, j]
    out["turn_starts"] = list(ctx.turn_starts)
    out["t_retract"] = ctx.t_retract
    return out


# ---------------------------------------------------------------------------------------------------
# Observation model (ADS-B as an OpenSky-style receiver network records it)
# ---------------------------------------------------------------------------------------------------

def draw_observation(seed, i, long_gaps):
    """All the randomness of one flight's observation, in a fixed order and size (independent of how
    long the flight lasts), so that a set and its twin share update times and noise."""
    r = stream(seed, K_OBS, i)
    o = {
        "loss_position": u(r, 0.02, 0.15),      # share of position messages not received
        "loss_velocity": u(r, 0.10, 0.40),
        "fades_per_10min": u(r, 0.0, 4.0),      # reception fades (no message at all)
        "vr_noise_fpm": u(r, 40.0, 150.0),      # baro-rate noise before the 64 ft/min quantisation
        "vr_filter_s": u(r, 0.0, 1.0),          # avionics smoothing lag of the vertical rate
        "vr_source": "baro" if r.uniform() < 0.7 else "gnss",
        "alt_noise_ft": 0.0,
        "alt_minus_one_ft": bool(r.uniform() < 0.1),  # a unit round trip puts values 1 ft low
        "spike_altitude_per_row": u(r, 0.0, 0.001),
        "spike_vr_per_row": u(r, 0.0, 0.0003),
        "long_gap": bool(r.uniform() < 0.2) and long_gaps,  # drawn either way: same numbers after it
        "long_gap_start_s": u(r, 60.0, 400.0),
        "long_gap_s": u(r, 10.0, 30.0),
        "position_noise_m": 5.0,
        "velocity_noise_kt": 0.3,
    }
    n_msg = int(T_MAX / 0.4) + 10
    # ADS-B transmits each squitter every 0.4-0.6 s (uniformly randomised)
    o["t_pos"] = r.uniform(0.0, 0.5) + np.cumsum(r.uniform(0.4, 0.6, n_msg))
    o["t_vel"] = r.uniform(0.0, 0.5) + np.cumsum(r.uniform(0.4, 0.6, n_msg))
    o["u_pos"] = r.uniform(size=n_msg)
    o["u_vel"] = r.uniform(size=n_msg)
    n_fade = 60
    gaps = r.exponential(600.0 / max(o["fades_per_10min"], 1e-6), n_fade)
    o["fade_start"] = np.cumsum(gaps)
    o["fade_len"] = r.uniform(2.0, 8.0, n_fade)
    o["z_alt"] = r.normal(size=n_msg)
    o["z_pos"] = r.normal(size=(n_msg, 2))
    o["z_vel"] = r.normal(size=(n_msg, 2))
    o["z_vr"] = r.normal(size=n_msg)
    o["u_spike_alt"] = r.uniform(size=n_msg)
    o["spike_alt_ft"] = r.uniform(5000.0, 25000.0, n_msg)
    o["u_spike_vr"] = r.uniform(size=n_msg)
    o["spike_vr_fpm"] = r.uniform(8000.0, 18000.0, n_msg) * np.where(r.uniform(size=n_msg) < 0.5, -1, 1)
    o["u_artefact"] = r.uniform(size=n_msg)
    return o


def received(times, u_loss, loss, o):
    ok = u_loss >= loss
    in_fade = np.zeros(times.shape, bool)
    for s, ln in zip(o["fade_start"], o["fade_len"]):
        if s > T_MAX:
            break
        in_fade |= (times >= s) & (times < s + ln)
    if o["long_gap"]:
        s = o["long_gap_start_s"]
        in_fade |= (times >= s) & (times < s + o["long_gap_s"])
    return ok & ~in_fade


def first_order_lag(t, x, tau):
    if tau <= 0:
        return x.copy()
    y = np.empty_like(x)
    y[0] = x[0]
    a = 1.0 - math.exp(-(t[1] - t[0]) / tau)
    for j in range(1, len(x)):
        y[j] = y[j - 1] + a * (x[j] - y[j - 1])
    return y


def observe(truth, plan, o, lag_stream=None, lag_s=0.0, layout="statevector"):
    """Rows of the flight as an ADS-B receiver network would write them (a list of dicts)."""
    t = truth["t"]
    t_end = t[-1] - 0.01
    lag_pos = lag_s if lag_stream == "altitude" else 0.0
    lag_vel = lag_s if lag_stream == "velocity" else 0.0

    def at(x, times):
        return np.interp(times, t, x)

    # position message stream: altitude, latitude, longitude (the vertical rate goes with it when
    # the altitude stream is the late one)
    tp = o["t_pos"]
    keep_p = (tp >= T_OUT0) & (tp <= t_end) & received(tp, o["u_pos"], o["loss_position"], o)
    ip = np.nonzero(keep_p)[0]
    tpk = tp[ip]
    alt = at(truth["hp"], tpk - lag_pos) / FT + o["alt_noise_ft"] * o["z_alt"][ip]
    alt = np.round(alt / 25.0) * 25.0
    if o["alt_minus_one_ft"]:
        alt = alt - (o["u_artefact"][ip] < 0.35)
    spike = o["u_spike_alt"][ip] < o["spike_altitude_per_row"]
    alt = np.where(spike, np.round((alt + o["spike_alt_ft"][ip]) / 25.0) * 25.0, alt)
    east = at(truth["east"], tpk - lag_pos) + o["position_noise_m"] * o["z_pos"][ip, 0]
    north = at(truth["north"], tpk - lag_pos) + o["position_noise_m"] * o["z_pos"][ip, 1]
    lat = plan.lat0 + np.degrees(north / aero.r_earth)
    lon = plan.lon0 + np.degrees(east / (aero.r_earth * math.cos(math.radians(plan.lat0))))

    # velocity message stream: east/north velocity in whole knots, vertical rate in 64 ft/min steps
    tv = o["t_vel"]
    keep_v = (tv >= T_OUT0) & (tv <= t_end) & received(tv, o["u_vel"], o["loss_velocity"], o)
    iv = np.nonzero(keep_v)[0]
    tvk = tv[iv]
    course = np.unwrap(truth["course"])
    gs_t = at(truth["gs"], tvk - lag_vel) / KT
    ch = at(course, tvk - lag_vel)
    ve = np.round(gs_t * np.sin(ch) + o["velocity_noise_kt"] * o["z_vel"][iv, 0])
    vn = np.round(gs_t * np.cos(ch) + o["velocity_noise_kt"] * o["z_vel"][iv, 1])
    gs = np.round(np.hypot(ve, vn))
    track = np.degrees(np.arctan2(ve, vn)) % 360.0
    vr_true = truth["vs_baro"] if o["vr_source"] == "baro" else truth["vs_geo"]
    vr_f = first_order_lag(t, vr_true / FPM, o["vr_filter_s"])
    vr_lag = lag_pos if lag_stream == "altitude" else lag_vel
    # AR(1) noise over the message times: baro-rate noise is correlated over a few seconds
    z = o["z_vr"][iv]
    noise = np.empty(len(iv))
    prev_t, prev = None, 0.0
    for j, (tj, zj) in enumerate(zip(tvk, z)):
        rho = 0.0 if prev_t is None else math.exp(-(tj - prev_t) / 3.0)
        prev = rho * prev + math.sqrt(1 - rho * rho) * zj
        noise[j], prev_t = prev, tj
    vr = at(vr_f, tvk - vr_lag) + o["vr_noise_fpm"] * noise
    vr = np.round(vr / 64.0) * 64.0
    vr = np.where(o["u_spike_vr"][iv] < o["spike_vr_per_row"], np.round(o["spike_vr_fpm"][iv] / 64.0) * 64.0, vr)

    rows = []
    if layout == "statevector":
        # one row per whole second with the latest value of each stream (OpenSky state vectors);
        # a second in which nothing at all was received has no row
        for k in range(int(math.ceil(T_OUT0)), int(math.floor(t_end)) + 1):
            jp = np.searchsorted(tpk, k, side="right") - 1
            jv = np.searchsorted(tvk, k, side="right") - 1
            new_p = jp >= 0 and tpk[jp] > k - 1
            new_v = jv >= 0 and tvk[jv] > k - 1
            if not (new_p or new_v) or jp < 0 or jv < 0:
                continue
            rows.append(_row(k, jp, jv, k - tpk[jp] <= MAX_STALE, k - tvk[jv] <= MAX_STALE,
                             alt, lat, lon, gs, track, vr))
    else:
        # one row per received position message at least 0.8 s after the previous row
        last = -1e9
        for jp, tk in enumerate(tpk):
            if tk - last < 0.8:
                continue
            jv = np.searchsorted(tvk, tk, side="right") - 1
            if jv < 0:
                continue
            last = tk
            rows.append(_row(tk, jp, jv, True, tk - tvk[jv] <= MAX_STALE, alt, lat, lon, gs, track, vr))
    return rows


def _row(time_s, jp, jv, pos_ok, vel_ok, alt, lat, lon, gs, track, vr):
    nan = float("nan")
    return {"t": float(time_s),
            "latitude": lat[jp] if pos_ok else nan, "longitude": lon[jp] if pos_ok else nan,
            "altitude": alt[jp] if pos_ok else nan,
            "groundspeed": gs[jv] if vel_ok else nan, "track": track[jv] if vel_ok else nan,
            "vertical_rate": vr[jv] if vel_ok else nan}


# ---------------------------------------------------------------------------------------------------
# Output
# ---------------------------------------------------------------------------------------------------

HEADER = ("timestamp", "icao24", "callsign", "typecode", "latitude", "longitude", "altitude", "groundspeed",
          "track", "vertical_rate")


def fmt(x, spec):
    return "" if x != x else format(x, spec)


def write_csv(path, plan, typecode, rows, layout):
    with open(path, "w", encoding="ascii", newline="") as f:
        f.write(",".join(HEADER) + "\n")
        for r in rows:
            ts = plan.start + dt.timedelta(seconds=r["t"])
            stamp = (ts.strftime("%Y-%m-%d %H:%M:%S") if layout == "statevector"
                     else ts.strftime("%Y-%m-%d %H:%M:%S.%f")[:-3]) + "+00:00"
            f.write(",".join([stamp, plan.icao24, plan.callsign, typecode, fmt(r["latitude"], ".10f"),
                              fmt(r["longitude"], ".10f"), fmt(r["altitude"], ".1f"),
                              fmt(r["groundspeed"], ".1f"), fmt(r["track"], ".10f"),
                              fmt(r["vertical_rate"], ".1f")]) + "\n")


def write_truth_track(path, truth):
    """The noise-free state on the integration grid (SI units), for checks."""
    keys = ["t", "hp", "h_geo", "tas", "cas", "mach", "mass", "thrust", "drag", "wave", "theta", "temp", "rho",
            "phi", "cl", "flap", "dT", "gs", "course", "w_along", "w_cross", "shear", "vs_geo", "vs_baro",
            "v_dot", "split", "fuel_flow", "east", "north"]
    cols = [truth[k] for k in keys]
    with open(path, "w", encoding="ascii") as f:
        f.write(",".join(keys) + "\n")
        for row in zip(*cols):
            f.write(",".join(f"{x:.8g}" for x in row) + "\n")


def window_summary(truth):
    """Duration and mean climb rate between 3,000 and 10,000 ft (pressure altitude)."""
    hp_ft = truth["hp"] / FT
    t = truth["t"]
    t3 = float(np.interp(3000.0, hp_ft, t))
    t10 = float(np.interp(10000.0, hp_ft, t))
    return {"t_3000ft_s": t3, "t_10000ft_s": t10, "window_s": t10 - t3,
            "mean_rate_fpm": 7000.0 / (t10 - t3) * 60.0,
            "cas_kt_at": {str(h): float(np.interp(h, hp_ft, truth["cas"])) / KT for h in (3000, 6000, 9500)}}


def prepare_out(out):
    """Create or reuse the output directory; refuse one that holds files this tool did not write."""
    if os.path.exists(out):
        if not os.path.isdir(out):
            raise SystemExit(f"simulate.py: --out {out} exists and is not a directory")
        entries = os.listdir(out)
        if entries and "truth.json" not in entries:
            raise SystemExit(f"simulate.py: --out {out} is not empty and holds no truth.json: refusing to "
                             "write into a directory this tool did not write")
        for name in entries:
            p = os.path.join(out, name)
            if name.endswith(".csv") or name == "truth.json":
                os.remove(p)
        tdir = os.path.join(out, "truth")
        if os.path.isdir(tdir):
            for name in os.listdir(tdir):
                if name.endswith(".csv"):
                    os.remove(os.path.join(tdir, name))
    else:
        os.makedirs(out)


def parse_args(argv):
    ap = argparse.ArgumentParser(
        description="Simulate ADS-B climbs (1,300-11,600 ft) of one airliner type with OpenAP physics "
                    "and one unmodelled effect; writes one CSV per flight and truth.json.")
    ap.add_argument("--effect", required=True, help="one of: " + ", ".join(EFFECTS))
    ap.add_argument("--type", required=True, dest="typecode", help="ICAO type: " + ", ".join(TYPES))
    ap.add_argument("--flights", type=int, default=6, help="flights in the set, 1-200 (default 6)")
    ap.add_argument("--seed", type=int, default=1, help="seed, a whole number >= 0 (default 1)")
    ap.add_argument("--out", required=True, help="output directory")
    ap.add_argument("--twin", action="store_true",
                    help="write the same set without the effect (same masses, schedules, noise, update times)")
    ap.add_argument("--layout", default="statevector", choices=("statevector", "irregular"),
                    help="rows on whole seconds like OpenSky state vectors (default), or at the "
                         "position messages' own irregular times")
    ap.add_argument("--long-gaps", action="store_true",
                    help="give about one flight in five a long reception gap (10-30 s); off by default")
    ap.add_argument("--strength", type=float, default=1.0,
                    help="scale the effect's size (its departure from no effect) by this factor, 0.25-4 "
                         "(default 1); the draws are the same at every strength")
    ap.add_argument("--truth-tracks", action="store_true",
                    help="also write the noise-free state of each flight to truth/<flight>.csv")
    a = ap.parse_args(argv)
    if a.effect not in EFFECTS:
        ap.error(f"--effect {a.effect!r} is not one of {', '.join(EFFECTS)}")
    a.typecode = a.typecode.upper()
    if a.typecode not in TYPES:
        ap.error(f"--type {a.typecode!r} is not supported; one of {', '.join(TYPES)}")
    if not 1 <= a.flights <= 200:
        ap.error(f"--flights {a.flights} is outside 1-200")
    if not 0.25 <= a.strength <= 4.0:
        ap.error(f"--strength {a.strength:g} is outside 0.25-4")
    if not 0 <= a.seed < 2 ** 63:
        ap.error(f"--seed {a.seed} is outside [0, 2^63)")
    return a


def main(argv=None):
    a = parse_args(sys.argv[1:] if argv is None else argv)
    ac = Airframe(a.typecode)
    plans = draw_plans(a.seed, a.flights, ac)
    eff_set, eff_flights = strengthen(a.effect, *draw_effect(a.effect, a.seed, plans, ac), a.strength)
    apply_effect = not a.twin
    prepare_out(a.out)
    if a.truth_tracks:
        os.makedirs(os.path.join(a.out, "truth"), exist_ok=True)
    lag_stream = eff_set.get("delayed") if (a.effect == "lag" and apply_effect) else None
    lag_s = eff_set.get("lag_s", 0.0) if lag_stream else 0.0
    flights = []
    for p, ef in zip(plans, eff_flights):
        truth = simulate_flight(ac, p, a.effect, eff_set, ef, apply_effect)
        o = draw_observation(a.seed, p.index, a.long_gaps)
        rows = observe(truth, p, o, lag_stream, lag_s, a.layout)
        name = f"{a.typecode}_{p.icao24}_{p.start.strftime('%Y%m%d%H%M')}_climb"
        write_csv(os.path.join(a.out, name + ".csv"), p, a.typecode, rows, a.layout)
        if a.truth_tracks:
            write_truth_track(os.path.join(a.out, "truth", name + ".csv"), truth)
        obs = {k: v for k, v in o.items() if not isinstance(v, np.ndarray)}
        obs["rows"] = len(rows)
        rec = {"file": name + ".csv", "icao24": p.icao24, "callsign": p.callsign,
               "mass_kg": p.mass_kg, "mass_end_kg": float(truth["mass"][-1]),
               "schedule": {"cas_climb_kt": p.cas_climb_kt, "low_start": p.low_start,
                            "cas_start_kt": p.cas_start_kt,
                            "initial_acceleration_ft": p.h_acc1_ft if p.low_start else None,
                            "initial_split": p.split1 if p.low_start else None,
                            "accelerates_near_10000ft": p.accel_near_10k,
                            "high_acceleration_ft": p.h_acc2_ft, "cas_high_kt": p.cas_high_kt,
                            "high_split": p.split2, "onset_s": p.tau_onset_s, "capture_kt": p.capture_kt,
                            "course_deg": p.course_deg},
               "effect": ef if apply_effect else {},
               "window": window_summary(truth), "observation": obs,
               "start_utc": p.start.isoformat()}
        if apply_effect and a.effect == "bank":
            rec["effect"] = dict(ef, turn_start_s=truth["turn_starts"])
        if apply_effect and a.effect == "config":
            rec["effect"] = dict(ef, retract_start_s=truth["t_retract"])
        flights.append(rec)
    truth_doc = {
        "generator": "validation/openap_sim/simulate.py",
        "openap_version": getattr(openap, "__version__", "2.6.2"),
        "effect": a.effect, "effect_applied": apply_effect and a.effect != "none", "twin": a.twin,
        "typecode": a.typecode, "engine": ac.engine, "seed": a.seed, "flights": flights,
        "effect_parameters": eff_set,
        "drag_polar": {"cd0": ac.cd0, "k": ac.k, "e": ac.e, "aspect_ratio": ac.span ** 2 / ac.S,
                       "wing_area_m2": ac.S, "source": "openap dragpolar (clean)"},
        "mass_limits_kg": {"oew": ac.oew, "mtow": ac.mtow},
        "thrust": "openap Thrust.climb (maximum climb), times the effect's factor where it has one",
        "layout": a.layout, "integration_step_s": DT,
        "constant_mass": not (apply_effect and a.effect == "fuelburn"),
    }
    with open(os.path.join(a.out, "truth.json"), "w", encoding="utf-8") as f:
        json.dump(truth_doc, f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
