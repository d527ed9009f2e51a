#!/usr/bin/env python3
"""Reference radiances for dusk's plane-parallel test, computed with DISORT.

DISORT (Stamnes et al. 1988; the C version cdisort 2.1.3) through the `pydisort` package from
PyPI (tested with pydisort 1.8.13): `pip install pydisort`, then `python3 generate.py >
reference.csv`. Each case is one homogeneous slab over a black surface, lit by a parallel beam
of unit flux normal to the beam (fbeam = 1), so radiances are per unit incident irradiance
(sr^-1), the units of dusk's `star.irradiance = "unit"`. Radiances are requested at the top
(user_tau = 0, upwelling) and 1e-4 of the slab above the bottom (downwelling, where dusk's
camera sits at 1 m in a 10 km slab), with 32 streams.

Conventions: DISORT's umu is the cosine of the propagation direction (umu < 0: downward) and
phi - phi0 the azimuth of propagation relative to the beam's; dusk's view elevation `el`
(looking up is positive) and azimuth relative to the star `az` map to umu = -sin(el) and
phi - phi0 = az.
"""
import math

import numpy as np
import torch
from pydisort import Disort, DisortOptions, scattering_moments

CASES = [
    # name, phase, single-scattering albedo, slab optical depth, solar zenith (deg)
    ("iso", "isotropic", 1.0, 0.5, 30.0),
    ("ray", "rayleigh", 0.9, 0.3, 60.0),
]
VIEWS = [
    # camera ("ground" at tau_bottom, "top" above the slab), view elevation, azimuth
    ("ground", 40.0, 0.0),  # 10° or 20° from the sun, whose disk DISORT leaves out
    ("ground", 60.0, 90.0),
    ("ground", 20.0, 180.0),
    ("top", -30.0, 0.0),
    ("top", -60.0, 180.0),
]
NSTR = 32
BOTTOM_FRACTION = 1.0 - 1e-4  # 1 m above the ground of a 10 km slab


def radiance(phase, ssa, tau, sza, umu, dphi, tau_out):
    op = DisortOptions().flags("usrtau,usrang,lamber,quiet")
    op.ds().nlyr = 1
    op.ds().nstr = NSTR
    op.ds().nmom = NSTR
    op.ds().nphase = NSTR
    op.user_tau(np.array([tau_out]))
    op.user_mu(np.array([umu]))
    op.user_phi(np.array([dphi]))
    ds = Disort(op)
    prop = torch.zeros((1, 2 + NSTR), dtype=torch.float64)
    prop[0, 0] = tau
    prop[0, 1] = ssa
    prop[0, 2:] = scattering_moments(NSTR, phase)
    bc = {
        "umu0": torch.tensor([math.cos(math.radians(sza))], dtype=torch.float64),
        "phi0": torch.tensor([0.0], dtype=torch.float64),
        "fbeam": torch.tensor([[1.0]], dtype=torch.float64),
        "albedo": torch.tensor([[0.0]], dtype=torch.float64),
        "fluor": torch.tensor([[0.0]], dtype=torch.float64),
        "fisot": torch.tensor([[0.0]], dtype=torch.float64),
    }
    ds.forward(prop, **bc)
    return float(ds.gather_rad().reshape(-1)[0])


def main():
    print("case,phase,ssa,tau,sza_deg,camera,view_elevation_deg,view_azimuth_deg,radiance_per_sr")
    for name, phase, ssa, tau, sza in CASES:
        for camera, el, az in VIEWS:
            umu = -math.sin(math.radians(el))
            tau_out = tau * BOTTOM_FRACTION if camera == "ground" else 0.0
            r = radiance(phase, ssa, tau, sza, umu, az, tau_out)
            print(f"{name},{phase},{ssa},{tau},{sza},{camera},{el},{az},{r:.8e}")


if __name__ == "__main__":
    main()
