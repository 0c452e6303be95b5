#!/usr/bin/env python3
"""The free vertical channel's height error that a gravity-model difference alone drives.

Along a truth's path (a rinskit truth CSV with lat [deg] and h [m] columns, e.g. the one
psins_trajectory.m writes), integrate the linearised vertical error equation
    dh'' = (2 gamma / a) dh + (g_record(L, h) - g_navigator(L, h))
with the record made with PSINS's gravity (its `earth`: g0 = 9.7803267715 m/s^2, f = 1/298.257,
height factor 1 - 2h/R' - 5h^2/R'^2, R' = Re (1 - f sin^2 L)) and rinskit navigating with WGS-84
normal gravity (earth/wgs84.cpp), once as is and once shifted to agree at the start (--gravity).
Prints the predicted final height error of each: docs/navigation.md, "Gravity of a record made
elsewhere".

    python3 scripts/psins/vertical_error_from_gravity.py data/recordings/psins-trajectory/truth.csv
"""
import csv
import math
import sys

# WGS-84 (NIMA TR8350.2), as include/rinskit/earth/wgs84.hpp.
A = 6378137.0
F = 1.0 / 298.257223563
E2 = F * (2.0 - F)
B = A * (1.0 - F)
OMEGA = 7.292115e-5
GM = 3.986004418e14
GAMMA_E = 9.7803253359
GAMMA_P = 9.8321849378
K = B * GAMMA_P / (A * GAMMA_E) - 1.0
M = OMEGA**2 * A * A * B / GM


def wgs84_gravity(lat, h):
    """Normal gravity [m/s^2]: Somigliana, then TR8350.2 eq. 4-3 in height."""
    s2 = math.sin(lat) ** 2
    g0 = GAMMA_E * (1.0 + K * s2) / math.sqrt(1.0 - E2 * s2)
    return g0 * (1.0 - 2.0 / A * (1.0 + F + M - 2.0 * F * s2) * h + 3.0 / (A * A) * h * h)


# PSINS's glvf defaults and its earth() gravity.
PSINS_RE = 6378137.0
PSINS_F = 1.0 / 298.257
PSINS_WIE = 7.2921151467e-5
PSINS_G0 = 9.7803267715
_m = PSINS_RE * PSINS_WIE**2 / PSINS_G0
PSINS_BETA = 5.0 / 2.0 * _m - PSINS_F - 17.0 / 14.0 * _m * PSINS_F
PSINS_BETA1 = (5.0 * _m * PSINS_F - PSINS_F**2) / 8.0


def psins_gravity(lat, h):
    sl, cl = math.sin(lat), math.cos(lat)
    g_lat = PSINS_G0 * (1.0 + PSINS_BETA * sl * sl - PSINS_BETA1 * (2.0 * sl * cl) ** 2)
    hr = h / (PSINS_RE * (1.0 - PSINS_F * sl * sl))
    return g_lat * (1.0 - 2.0 * hr - 5.0 * hr * hr)


def read_path(path):
    """Times [s], latitudes [rad] and heights [m] of a truth CSV, by column name."""
    with open(path) as f:
        rows = list(csv.reader(line for line in f if not line.startswith("#")))
    names = [c.split("[")[0].strip().lower() for c in rows[0]]
    it, il, ih = names.index("t"), names.index("lat"), names.index("h")
    data = [(float(r[it]), math.radians(float(r[il])), float(r[ih])) for r in rows[1:] if r]
    return [d[0] for d in data], [d[1] for d in data], [d[2] for d in data]


def height_error(t, lat, h, offset, substeps=10):
    """Integrate the equation between the rows (linear path in between); returns dh, dv_U."""
    dh = dv = 0.0
    for i in range(len(t) - 1):
        dt = (t[i + 1] - t[i]) / substeps
        for j in range(substeps):
            x = (j + 0.5) / substeps
            li = lat[i] + (lat[i + 1] - lat[i]) * x
            hi = h[i] + (h[i + 1] - h[i]) * x
            g_nav = wgs84_gravity(li, hi) + offset
            dv += (2.0 * g_nav / A * dh + psins_gravity(li, hi) - g_nav) * dt
            dh += dv * dt
    return dh, dv


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    t, lat, h = read_path(sys.argv[1])
    g_psins = psins_gravity(lat[0], h[0])
    offset = g_psins - wgs84_gravity(lat[0], h[0])
    print(f"PSINS gravity at the start {g_psins:.10f} m/s^2, {offset:.4e} m/s^2 above WGS-84")
    for name, o in (("WGS-84 normal gravity", 0.0), (f"--gravity '{g_psins:.10f} m/s^2'", offset)):
        dh, dv = height_error(t, lat, h, o)
        print(f"{name}: height error {dh:.3f} m, vertical velocity error {dv:.2e} m/s after {t[-1]:.0f} s")


if __name__ == "__main__":
    main()
