#!/usr/bin/env python3
"""Reference radiances for dusk's plane-parallel test (`tests/disort.rs`), computed with DISORT.

DISORT (Stamnes et al. 1988; the C version cdisort 2.1.3) through the `pydisort` package from
PyPI, version 1.8.13 (`pip install pydisort==1.8.13`, which brings torch), then
`python3 generate.py > reference.csv`. With 32 streams this script reproduces the ten radiances
of the earlier 32-stream reference (cases `iso` and `ray`) to the 9 digits printed.

Each case is one homogeneous slab over a Lambertian surface (albedo 0 or 0.3), lit by a
parallel beam of unit flux normal to the beam (fbeam = 1), so radiances are per unit incident
irradiance (sr^-1), the units of dusk's `star.irradiance = "unit"`. Radiances are requested at
the top (user_tau = 0, upwelling) and 1e-4 of the slab above the bottom (downwelling, where
dusk's camera sits at 1 m in a 10 km slab).

A slab holds one or two constituents, each with a phase function and scattering and absorption
optical depths at the reference wavelength 550 nm that scale as (lambda / 550 nm)^-exponent,
as dusk's `angstrom` coefficients do. DISORT gets the combined optical depth, the combined
single-scattering albedo and the scattering-weighted mean of the constituents' Legendre
moments (isotropic: chi_0 = 1 only; Rayleigh: chi_0 = 1, chi_2 = 0.1; Henyey-Greenstein:
chi_l = g^l).

Streams: NSTR = 128 with nmom = nstr (0.76^128 < 1e-15, so the phase functions are exact and
DISORT's delta-M truncation removes nothing) and accur = 0 (every azimuthal term is summed).
Convergence is checked, not assumed: every radiance is also computed with 2 * NSTR streams, and
the script aborts if the two differ by more than 1e-4 relative.

Conventions: DISORT's umu is the cosine of the propagation direction (umu < 0: downward) and
phi - phi0 the azimuth of propagation relative to the beam's; dusk's view elevation `el`
(looking up is positive) and azimuth relative to the star `az` map to umu = -sin(el) and
phi - phi0 = az.
"""
import math
import sys

import numpy as np
import torch
from pydisort import Disort, DisortOptions

REFERENCE_NM = 550.0
NSTR = 128
CHECK_NSTR = 2 * NSTR
TOLERANCE = 1e-4
BOTTOM_FRACTION = 1.0 - 1e-4  # 1 m above the ground of a 10 km slab

# A constituent: phase, g (HG only, else 0), scattering and absorption optical depth at
# 550 nm, Angstrom exponent of both.
ISO = ("isotropic", 0.0, 0.5, 0.0, 0.0)
RAY_GREY = ("rayleigh", 0.0, 0.27, 0.03, 0.0)
AIR = ("rayleigh", 0.0, 0.1, 0.0, 4.0)
AEROSOL = ("henyey-greenstein", 0.76, 0.2, 0.05, 1.3)

CASES = [
    # name, wavelength (nm), solar zenith (deg), ground albedo, constituents
    ("iso", 550.0, 30.0, 0.0, [ISO]),
    ("ray", 550.0, 60.0, 0.0, [RAY_GREY]),
    ("ray-albedo", 550.0, 60.0, 0.3, [RAY_GREY]),
    ("mix-450", 450.0, 60.0, 0.0, [AIR, AEROSOL]),
    ("mix-650", 650.0, 60.0, 0.0, [AIR, AEROSOL]),
    ("mix-450-albedo", 450.0, 60.0, 0.3, [AIR, AEROSOL]),
    ("mix-650-albedo", 650.0, 60.0, 0.3, [AIR, AEROSOL]),
]
VIEWS = [
    # camera ("ground" at tau_bottom, "top" above the slab), view elevation, azimuth
    ("ground", 40.0, 0.0),  # 10° or 20° from the sun, whose disk DISORT leaves out
    ("ground", 60.0, 90.0),
    ("ground", 20.0, 180.0),
    ("top", -30.0, 0.0),
    ("top", -60.0, 180.0),
]


def moments(phase, g, nmom):
    """Legendre moments chi_1 .. chi_nmom (chi_0 = 1 is implied)."""
    chi = np.zeros(nmom)
    if phase == "rayleigh":
        chi[1] = 0.1
    elif phase == "henyey-greenstein":
        chi = g ** np.arange(1, nmom + 1)
    elif phase != "isotropic":
        raise ValueError(phase)
    return chi


def slab(constituents, wavelength_nm, nmom):
    """Combined optical depth, single-scattering albedo and moments at one wavelength."""
    tau_s = tau_a = 0.0
    chi = np.zeros(nmom)
    for phase, g, s, a, exponent in constituents:
        f = (wavelength_nm / REFERENCE_NM) ** -exponent
        tau_s += s * f
        tau_a += a * f
        chi += s * f * moments(phase, g, nmom)
    return tau_s + tau_a, tau_s / (tau_s + tau_a), chi / tau_s


def radiance(nstr, constituents, wavelength_nm, albedo, sza, umu, dphi, tau_out_fraction):
    tau, ssa, chi = slab(constituents, wavelength_nm, nstr)
    op = DisortOptions().flags("usrtau,usrang,lamber,quiet")
    op.accur(0.0)
    op.ds().nlyr = 1
    op.ds().nstr = nstr
    op.ds().nmom = nstr
    op.ds().nphase = nstr
    op.user_tau(np.array([tau * tau_out_fraction]))
    op.user_mu(np.array([umu]))
    op.user_phi(np.array([dphi]))
    ds = Disort(op)
    prop = torch.zeros((1, 2 + nstr), dtype=torch.float64)
    prop[0, 0] = tau
    prop[0, 1] = ssa
    prop[0, 2:] = torch.from_numpy(chi)
    bc = {
        "umu0": torch.tensor([math.cos(math.radians(sza))], dtype=torch.float64),
        "phi0": torch.tensor([0.0], dtype=torch.float64),
        "fbeam": torch.tensor([[1.0]], dtype=torch.float64),
        "albedo": torch.tensor([[albedo]], dtype=torch.float64),
        "fluor": torch.tensor([[0.0]], dtype=torch.float64),
        "fisot": torch.tensor([[0.0]], dtype=torch.float64),
    }
    ds.forward(prop, **bc)
    return float(ds.gather_rad().reshape(-1)[0]), tau, ssa


def constituent_columns(c):
    if c is None:
        return "none,0,0,0,0"
    phase, g, s, a, exponent = c
    return f"{phase},{g},{s},{a},{exponent}"


def main():
    print(f"# DISORT (cdisort 2.1.3 via pydisort 1.8.13), {NSTR} streams, nmom = nstr, accur = 0;")
    print(f"# each value agrees with {CHECK_NSTR} streams to < {TOLERANCE:g} relative (generate.py checks).")
    print("# c1_*, c2_*: the constituents (phase, HG g, scattering and absorption optical depth at")
    print("# 550 nm, Angstrom exponent of both); tau, ssa: DISORT's combined slab at the wavelength.")
    print(
        "case,wavelength_nm,sza_deg,ground_albedo,"
        "c1_phase,c1_g,c1_tau_scattering_550,c1_tau_absorption_550,c1_angstrom_exponent,"
        "c2_phase,c2_g,c2_tau_scattering_550,c2_tau_absorption_550,c2_angstrom_exponent,"
        "tau,ssa,camera,view_elevation_deg,view_azimuth_deg,radiance_per_sr"
    )
    worst = 0.0
    for name, wl, sza, albedo, cs in CASES:
        for camera, el, az in VIEWS:
            umu = -math.sin(math.radians(el))
            frac = BOTTOM_FRACTION if camera == "ground" else 0.0
            r, tau, ssa = radiance(NSTR, cs, wl, albedo, sza, umu, az, frac)
            r2, _, _ = radiance(CHECK_NSTR, cs, wl, albedo, sza, umu, az, frac)
            rel = abs(r / r2 - 1.0)
            worst = max(worst, rel)
            if rel >= TOLERANCE:
                sys.exit(
                    f"{name} {camera} el {el} az {az}: {NSTR} streams {r:.8e}, "
                    f"{CHECK_NSTR} streams {r2:.8e} ({rel:.1e} relative): not converged"
                )
            c1 = constituent_columns(cs[0])
            c2 = constituent_columns(cs[1] if len(cs) > 1 else None)
            print(
                f"{name},{wl},{sza},{albedo},{c1},{c2},{tau:.10g},{ssa:.10g},"
                f"{camera},{el},{az},{r:.8e}"
            )
    print(f"largest |{NSTR} / {CHECK_NSTR} streams - 1| = {worst:.1e}", file=sys.stderr)


if __name__ == "__main__":
    main()
