#!/usr/bin/env python3
"""Physics checks of simulate.py on its noise-free truth.

1. Climb performance per type: mean climb rate and time through 3,000-10,000 ft at a light and a
   heavy mass, and how well the CAS is held at the climb CAS.
2. Energy balance per effect: thrust and drag are recomputed here, straight from OpenAP at the
   recorded states (not through the simulator's force function), and the rates of the recorded
   TAS and geometric altitude are taken by central differences; the residual
       (T - D) V - m V dV/dt - m g dh/dt - m V cos(gamma) dW/dt
   is reported relative to the excess power (T - D) V.

    check_physics.py [--types A320,B744] [--effects none,bank] [--seed 5]
"""

import argparse
import math
import os
import sys

import numpy as np

sys.dont_write_bytecode = True  # leave no __pycache__ next to the sources
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import simulate as sim  # noqa: E402
from openap import aero  # noqa: E402


def plan_with(plans, mass=None, low_start=False, near10=False):
    p = plans[0]
    if mass is not None:
        p.mass_kg = mass
    p.low_start = low_start
    if not low_start:
        p.cas_start_kt = p.cas_climb_kt
    p.accel_near_10k = near10
    if not near10:
        p.h_acc2_ft = 10300.0
    return p


def performance(typecodes, seed):
    print("climb performance (ISA, no wind, maximum climb thrust, constant CAS through the window)")
    print(f"{'type':5s} {'mass':>9s} {'m/MTOW':>6s} {'CAS':>5s} {'3-10 kft':>8s} {'mean':>6s} "
          f"{'@3kft':>6s} {'@9.5kft':>7s} {'CAS spread':>10s}")
    for tc in typecodes:
        ac = sim.Airframe(tc)
        for frac in ("light", "heavy"):
            plans = sim.draw_plans(seed, 1, ac)
            m = ac.oew + 0.30 * (ac.mtow - ac.oew) if frac == "light" else 0.95 * ac.mtow
            p = plan_with(plans, mass=m)
            p.cas_climb_kt = p.cas_start_kt = 250.0
            tr = sim.simulate_flight(ac, p, "none", {}, {}, True)
            w = sim.window_summary(tr)
            hp_ft = tr["hp"] / sim.FT
            sel = (hp_ft >= 3000) & (hp_ft <= 10000)
            cas = tr["cas"][sel] / sim.KT
            r3 = np.interp(3000, hp_ft, tr["vs_baro"]) / sim.FPM
            r9 = np.interp(9500, hp_ft, tr["vs_baro"]) / sim.FPM
            print(f"{tc:5s} {m:9.0f} {m / ac.mtow:6.2f} {250:5.0f} {w['window_s']:7.0f}s {w['mean_rate_fpm']:6.0f} "
                  f"{r3:6.0f} {r9:7.0f} {cas.max() - cas.min():9.4f}kt")


def energy_residual(ac, tr, effect, eff_set):
    t = tr["t"]
    v = tr["tas"]
    m = tr["mass"]
    hp = tr["hp"]
    vs_geo = np.gradient(tr["h_geo"], t)
    v_dot = np.gradient(v, t)
    w_dot = np.gradient(tr["w_along"], t)
    theta = tr["theta"]
    # thrust and drag straight from OpenAP at the recorded state
    factor = 1.0
    thrust = np.array([ac.thrust.climb(vi / sim.KT, h / sim.FT, vb / sim.FPM, dT=d)
                       for vi, h, vb, d in zip(v, hp, vs_geo / theta, tr["dT"])], float)
    rho = aero.pressure(hp) / (aero.R * (aero.temperature(hp) + tr["dT"]))
    h_rho = sim.density_altitude(rho) / sim.FT
    n = 1.0 / np.cos(tr["phi"])
    drag = []
    for j in range(len(t)):
        if tr["flap"][j] > 0:
            d = ac.drag.nonclean(m[j] * n[j], v[j] / sim.KT, h_rho[j], tr["flap"][j], vs_geo[j] / sim.FPM)
        else:
            d = ac.drag.clean(m[j] * n[j], v[j] / sim.KT, h_rho[j], vs_geo[j] / sim.FPM)
        drag.append(float(d))
    drag = np.array(drag)
    if effect == "compressibility":
        qs = 0.5 * rho * v ** 2 * ac.S
        cos_g = np.sqrt(1 - (vs_geo / v) ** 2)
        cl = n * m * sim.G0 * cos_g / qs
        mcr = eff_set["critical_mach_at_cl_0.5"] - 0.08 * (cl - 0.5)
        mach = v / np.sqrt(1.4 * aero.R * (aero.temperature(hp) + tr["dT"]))
        drag = drag + 20 * np.maximum(mach - mcr, 0) ** 4 * qs
    if effect in ("derate", "thrust"):
        # the factor is the ratio of the recorded thrust to OpenAP's maximum climb thrust
        factor = float(np.median(tr["thrust"] / thrust))
        thrust = thrust * factor
    cos_g = np.sqrt(1 - (vs_geo / v) ** 2)
    power = (thrust - drag) * v
    rhs = m * v * v_dot + m * sim.G0 * vs_geo + m * v * cos_g * w_dot
    inner = slice(2, -2)  # central differences at the ends are one-sided
    rel = (power - rhs)[inner] / power[inner]
    return rel, factor


def balance(typecodes, effects, seed):
    print("\nenergy balance on the noise-free truth: residual / (T - D) V over each flight")
    print(f"{'type':5s} {'effect':16s} {'rms':>9s} {'max':>9s} {'notes'}")
    for tc in typecodes:
        ac = sim.Airframe(tc)
        for effect in effects:
            plans = sim.draw_plans(seed, 2, ac)
            eff_set, eff_fl = sim.draw_effect(effect, seed, plans, ac)
            worst = []
            notes = []
            for p, ef in zip(plans, eff_fl):
                tr = sim.simulate_flight(ac, p, effect, eff_set, ef, True)
                rel, factor = energy_residual(ac, tr, effect, eff_set)
                worst.append(rel)
                if effect in ("derate", "thrust"):
                    notes.append(f"factor {factor:.3f} (drawn {ef['thrust_factor']:.3f})")
                if effect == "fuelburn":
                    notes.append(f"burnt {p.mass_kg - tr['mass'][-1]:.0f} kg")
                if effect == "bank":
                    notes.append(f"max bank {math.degrees(np.abs(tr['phi']).max()):.0f} deg")
                if effect == "wind":
                    notes.append(f"along-track wind {tr['w_along'].min():+.0f}..{tr['w_along'].max():+.0f} m/s")
                if effect == "temperature":
                    notes.append(f"dT {tr['dT'].min():+.1f}..{tr['dT'].max():+.1f} K")
                if effect == "compressibility":
                    notes.append(f"max wave dC_D {np.max(tr['wave'] / (0.5 * tr['rho'] * tr['tas'] ** 2 * ac.S)):.5f}")
                if effect == "config":
                    notes.append(f"flap {ef['flap_deg']:.0f} deg to {ef['retract_ft']:.0f} ft")
            r = np.concatenate(worst)
            print(f"{tc:5s} {effect:16s} {np.sqrt(np.mean(r ** 2)):9.2e} {np.max(np.abs(r)):9.2e} {'; '.join(notes)}")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--types", default="A319,A320,A321,A332,A333,B737,B738,B739,B744,B772,B77W,B788,E190")
    ap.add_argument("--balance-types", default="A320,B744")
    ap.add_argument("--effects", default=",".join(sim.EFFECTS[:-2] + ("compressibility",)))
    ap.add_argument("--seed", type=int, default=5)
    a = ap.parse_args()
    performance(a.types.split(","), a.seed)
    effects = [e for e in a.effects.split(",") if e != "lag"]  # lag changes only the observation
    balance(a.balance_types.split(","), effects, a.seed)


if __name__ == "__main__":
    main()
