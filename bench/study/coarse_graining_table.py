#!/usr/bin/env python3
"""Coarse-graining validation table (issue 16 item 5) from a study database.

    bench/study/coarse_graining_table.py DB [BIN]

Reads the results of sweeps/study/coarse-graining.textproto and sweeps/study/porosity-step.textproto
(read-only; the axis values come from sweep_jobs) and prints, as Markdown:

1. per scale s, pull-off force f0 (nominal) and pre-compression: p(0.05 m) in kPa, n and porosity as the
   mean and sample standard deviation over the seeds, and the cost (spheres, wall seconds per job);
2. each s > 1 against s = 1: the differences of the seed means of ln p(0.05 m), n and porosity, and
   whether they lie within the seed scatter. The criterion is fixed here, before any result is read:
   |difference of means| <= 2 * sqrt(sd_1^2 / m_1 + sd_s^2 / m_s) (two standard errors of the
   difference; m = seeds), i.e. the coarse bed's mean cannot be told from the fine bed's at ~95 %.
   Beside it, |difference| / sd_1 (in seed standard deviations of s = 1): the issue's reading, "within
   the seed scatter of s = 1", is |difference| <= 2 sd_1, which ignores the coarse bed's own scatter
   (a noisy coarse bed cannot pass by being noisy); the chosen s must pass both;
3. the largest s for which ln p(0.05 m) and porosity pass at every (f0, pre-compression) point, and
   every smaller s passes too;
4. the porosity-step series: porosity against f0 at each s (seed 1, pre-compression 0);
5. if the database holds sweeps/study/coarse-graining-bond.textproto (deposition at the fine bed's Bond
   number), its points against s = 1 of the first study by the same tests.

p(0.05 m) is read from the stored curve by linear interpolation in the sinkage (the paper's zero rule:
sinkage zero at the first save point with non-zero pressure), not from the fit.
"""
import math
import sqlite3
import sys
from collections import defaultdict

Z_REF = 0.05  # m


def axis_map(text):
    out = {}
    for part in text.split(";"):
        if "=" in part:
            k, v = part.split("=", 1)
            out[k] = float(v)
    return out


def p_at(curve, z):
    prev = None
    for s, p in curve:
        if s >= z:
            if prev is None or s == prev[0]:
                return p
            f = (z - prev[0]) / (s - prev[0])
            return prev[1] + f * (p - prev[1])
        prev = (s, p)
    return None  # curve shorter than z


def mean_sd(xs):
    xs = [x for x in xs if x is not None]
    if not xs:
        return None, None, 0
    m = sum(xs) / len(xs)
    if len(xs) < 2:
        return m, None, len(xs)
    return m, math.sqrt(sum((x - m) ** 2 for x in xs) / (len(xs) - 1)), len(xs)


def fmt(x, spec):
    return "-" if x is None else format(x, spec)


def main():
    if len(sys.argv) < 2:
        sys.exit("usage: coarse_graining_table.py DB")
    db = sqlite3.connect(f"file:{sys.argv[1]}?mode=ro", uri=True)
    rows = db.execute(
        """SELECT s.name, sj.axis_values, j.id, j.seed, j.state, r.n, r.porosity, r.spheres, r.wall_s,
                  r.fit_ok, j.last_error
           FROM sweep_jobs sj JOIN sweeps s ON s.id = sj.sweep_id JOIN jobs j ON j.id = sj.job_id
           LEFT JOIN results r ON r.job_id = j.id""").fetchall()
    jobs = {}  # job id -> record (a job may belong to both sweeps)
    for name, axes, jid, seed, state, n, por, spheres, wall, fit_ok, err in rows:
        a = axis_map(axes)
        rec = jobs.setdefault(jid, dict(s=a.get("coarse_graining_scale", 1.0),
                                         f0=a.get("material.eepa.pull_off_force_n"),
                                         pre=a.get("bed.precompression_m"), seed=seed, state=state,
                                         n=n if fit_ok else None, porosity=por, spheres=spheres,
                                         wall=wall, err=err, sweeps=set()))
        rec["sweeps"].add(name)
    for jid, rec in jobs.items():
        curve = db.execute("SELECT sinkage_m, pressure_pa FROM curves WHERE job_id = ? ORDER BY idx",
                           (jid,)).fetchall()
        rec["p"] = p_at(curve, Z_REF) if curve else None

    failed = [r for r in jobs.values() if r["state"] != "done"]
    print(f"{len(jobs)} jobs, {len(jobs) - len(failed)} done, {len(failed)} not done")
    for r in failed:
        print(f"  not done: s {r['s']} f0 {r['f0']} pre {r['pre']} seed {r['seed']}: {r['state']} "
              f"{r['err'] or ''}")

    main_jobs = [r for r in jobs.values() if "study-coarse-graining" in r["sweeps"] and r["state"] == "done"]
    bond_jobs = [r for r in jobs.values() if "study-coarse-graining-bond" in r["sweeps"] and r["state"] == "done"]
    groups = defaultdict(list)
    for r in main_jobs:
        groups[(r["s"], r["f0"], r["pre"])].append(r)
    scales = sorted({k[0] for k in groups})
    points = sorted({(k[1], k[2]) for k in groups}, key=lambda t: (-t[0], t[1]))

    bond_groups = defaultdict(list)
    for r in bond_jobs:
        bond_groups[(r["s"], r["f0"], r["pre"])].append(r)

    def stats(s, f0, pre, source=None):
        g = (groups if source is None else source).get((s, f0, pre), [])
        lnp = mean_sd([math.log(r["p"]) if r["p"] and r["p"] > 0 else None for r in g])
        return dict(g=g, lnp=lnp, n=mean_sd([r["n"] for r in g]), por=mean_sd([r["porosity"] for r in g]),
                    spheres=mean_sd([r["spheres"] for r in g])[0], wall=mean_sd([r["wall"] for r in g])[0])

    print("\n### Response against s (mean +- sd over seeds)\n")
    print("| s | radius, m | f0 (nominal), N | pre-compression, m | seeds | p(0.05 m), kPa | n | porosity | spheres | wall s / job |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for s in scales:
        for f0, pre in points:
            st = stats(s, f0, pre)
            if not st["g"]:
                continue
            m, sd, k = st["lnp"]
            p = None if m is None else math.exp(m) / 1e3
            psd = None if sd is None or p is None else p * sd
            print(f"| {s:g} | {0.01 * s:.4f} | {f0:g} | {pre:g} | {k} | {fmt(p, '.1f')} +- {fmt(psd, '.1f')} | "
                  f"{fmt(st['n'][0], '.3f')} +- {fmt(st['n'][1], '.3f')} | "
                  f"{fmt(st['por'][0], '.4f')} +- {fmt(st['por'][1], '.4f')} | {fmt(st['spheres'], '.0f')} | "
                  f"{fmt(st['wall'], '.0f')} |")

    def within(a, b):
        (ma, sa, na), (mb, sb, nb) = a, b
        if ma is None or mb is None or sa is None or sb is None:
            return None, None, None
        d = mb - ma
        se = math.sqrt(sa * sa / na + sb * sb / nb)
        return d, se, abs(d) <= 2 * se

    def compare(ref, st, key):
        """(difference, SE, |difference| / sd_1, passes both tests) of one quantity against s = 1."""
        d, se, ok = within(ref[key], st[key])
        sd1 = ref[key][1]
        ratio = None if d is None or not sd1 else abs(d) / sd1
        return d, se, ratio, None if ok is None else (ok and ratio is not None and ratio <= 2)

    def cells_text(cells):
        return " | ".join(f"{fmt(d, '+.4f')} | {fmt(None if se is None else 2 * se, '.4f')} | {fmt(r, '.1f')} | "
                          f"{'-' if ok is None else ('yes' if ok else 'NO')}" for d, se, r, ok in cells)

    print("\n### Each s against s = 1: difference of seed means, and 2 standard errors of the difference\n")
    print("| s | f0, N | pre, m | d ln p(0.05 m) | 2 SE | / sd_1 | ok | d n | 2 SE | / sd_1 | ok | d porosity | 2 SE | / sd_1 | ok |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    passes = {}
    for s in scales:
        if s == 1.0:
            continue
        all_ok = True
        for f0, pre in points:
            ref, st = stats(1.0, f0, pre), stats(s, f0, pre)
            if not ref["g"] or not st["g"]:
                all_ok = False
                continue
            cells = [compare(ref, st, key) for key in ("lnp", "n", "por")]
            if cells[0][3] is not True or cells[2][3] is not True:  # n is reported, not judged
                all_ok = False
            print(f"| {s:g} | {f0:g} | {pre:g} | " + cells_text(cells) + " |")
        passes[s] = all_ok
    chosen = 1.0
    for s in sorted(passes):
        if not passes[s]:
            break
        chosen = s
    print(f"\nLargest s whose ln p(0.05 m) and porosity pass both tests at every point "
          f"(and every smaller s does too): **s = {chosen:g}**" +
          ("" if passes else " (no s > 1 in the database yet)"))
    for s in sorted(passes):
        print(f"- s = {s:g}: {'passes' if passes[s] else 'fails'}")

    series = defaultdict(dict)
    for r in jobs.values():
        if "study-porosity-step" in r["sweeps"] and r["state"] == "done" and r["seed"] == 1 and r["pre"] == 0:
            series[r["s"]][r["f0"]] = r["porosity"]
    if series:
        f0s = sorted({f for d in series.values() for f in d}, reverse=True)
        print("\n### Porosity step over f0 (nominal; seed 1, pre-compression 0)\n")
        print("| s | " + " | ".join(f"f0 {f:g} N" for f in f0s) + " |")
        print("|---|" + "---|" * len(f0s))
        for s in sorted(series):
            print(f"| {s:g} | " + " | ".join(fmt(series[s].get(f), ".4f") for f in f0s) + " |")
        ref = stats(1.0, 0.0, 0.0)["por"]
        if ref[1] is not None:
            print(f"\nSeed scatter of porosity at s = 1, f0 0, pre-compression 0: sd {ref[1]:.4f} over {ref[2]} seeds.")

    if bond_groups:
        print("\n### Deposition at the fine bed's Bond number (f0 x s^3 while the bed is built) against s = 1\n")
        print("| s | f0, N | pre, m | seeds | p(0.05 m), kPa | porosity | d ln p | 2 SE | / sd_1 | ok | d porosity | 2 SE | / sd_1 | ok |")
        print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
        for (s, f0, pre) in sorted(bond_groups, key=lambda k: (k[0], -k[1], k[2])):
            ref, st = stats(1.0, f0, pre), stats(s, f0, pre, bond_groups)
            cells = [compare(ref, st, key) for key in ("lnp", "por")]
            m, sd, k = st["lnp"]
            p = None if m is None else math.exp(m) / 1e3
            psd = None if sd is None or p is None else p * sd
            print(f"| {s:g} | {f0:g} | {pre:g} | {k} | {fmt(p, '.1f')} +- {fmt(psd, '.1f')} | "
                  f"{fmt(st['por'][0], '.4f')} +- {fmt(st['por'][1], '.4f')} | " + cells_text(cells) + " |")


if __name__ == "__main__":
    main()
