#!/usr/bin/env python3
"""Writes the paper's Table 2 soils (shared/data/paper-cdt.csv) as measured-format p-z curves for
`soilsweep diagnose`: p = (kc/b + kphi) z^n with b = plate radius, on the CDT plates of 0.1016 and
0.1524 m, sinkage 1..50 mm. No noise: these are the published laws, not raw trials. Sets whose law
gives p <= 0 on a plate are reported and left out (they cannot describe a soil)."""
import csv, math, os, sys

here = os.path.dirname(os.path.abspath(__file__))
src = sys.argv[1] if len(sys.argv) > 1 else os.path.join(here, "..", "..", "data", "shared", "data", "paper-cdt.csv")
rows = [r for r in csv.DictReader(l for l in open(src) if not l.startswith("#")) if r["kind"] == "table2"]
for r in rows:
    n, kc, kphi = float(r["n"]), float(r["kc_kN_per_m_n1"]) * 1e3, float(r["kphi_kN_per_m_n2"]) * 1e3
    slug = r["name"].lower().replace(" ", "-")
    out, bad = [], []
    for d in (0.1016, 0.1524):
        k = kc / (d / 2) + kphi
        if k <= 0:
            bad.append(d)
            continue
        for i in range(1, 51):
            z = 0.001 * i
            out.append((f"table2-{d}", d, i, z * 1e3, k * z ** n / 1e3))
    if bad:
        print(f"{r['name']}: k = kc/b + kphi <= 0 on plate(s) {bad} m: no curve", file=sys.stderr)
    if not out:
        continue
    path = os.path.join(here, f"table2-{slug}.csv")
    with open(path, "w") as f:
        f.write(f"# paper Table 2 ({r['name']}): n={n}, kc={kc/1e3} kN/m^(n+1), kphi={kphi/1e3} kN/m^(n+2); "
                "p = (kc/b + kphi) z^n, b = plate radius; written by docs/diagnosis/make_table2_curves.py\n")
        f.write("trial,plate_diameter_m,point,sinkage_mm,pressure_kPa\n")
        for t in out:
            f.write(f"{t[0]},{t[1]},{t[2]},{t[3]:.3f},{t[4]:.6g}\n")
    print(path)
