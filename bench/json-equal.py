#!/usr/bin/env python3
"""Compares two behaviour snapshots (bench/behaviour-snapshot.sh) by value.

    bench/json-equal.py [--replace OLD=NEW ...] [--rel-tol R] [--ignore-dates] A B

Every file under A is compared with the file of the same path under B (a file on one side only is
a difference). A file whose text holds JSON (a document, JSON lines, or JSON between plain lines,
as in `spec show --json` and the "rc=N" line the snapshot appends) is compared as a sequence of
parsed JSON values and plain lines: the values must be equal (same keys in the same order, same
strings and booleans, numbers equal; an integer equals the same float, 10 == 10.0) and the plain
lines identical. Any other file is compared byte for byte. Numbers are compared exactly unless
--rel-tol is given. --replace rewrites OLD to NEW in A's text before comparing (e.g. a baseline
captured in another checkout: --replace /work/main=ROOT). --ignore-dates drops the lines of .md
files that hold a date (the "sweep finished" date of reproduction.md).

Prints each differing file with the first difference and exits 1 if any; 0 when all are equal.
"""
import argparse
import json
import math
import os
import re
import sys

DATE = re.compile(r"\b\d{4}-\d{2}-\d{2}\b")


def segments(text):
    """The text as a list of ('json', value) and ('line', str), or None without any JSON."""
    dec = json.JSONDecoder(object_pairs_hook=lambda pairs: ("object", pairs))
    out, i, found = [], 0, False
    while i < len(text):
        if text[i] in "{[":
            try:
                value, end = dec.raw_decode(text, i)
                out.append(("json", value))
                found = True
                i = end
                if i < len(text) and text[i] == "\n":
                    i += 1
                continue
            except json.JSONDecodeError:
                pass
        end = text.find("\n", i)
        end = len(text) if end < 0 else end
        out.append(("line", text[i:end]))
        i = end + 1
    return out if found else None


def is_num(v):
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def diff_value(a, b, tol, where):
    """The first difference between two parsed JSON values, or None."""
    if is_num(a) and is_num(b):
        if a == b:
            return None
        if tol and math.isfinite(a) and math.isfinite(b) and abs(a - b) <= tol * max(abs(a), abs(b)):
            return None
        return f"{where}: {a!r} != {b!r}"
    if isinstance(a, tuple) and isinstance(b, tuple):  # objects, as ordered (key, value) pairs
        ka, kb = [k for k, _ in a[1]], [k for k, _ in b[1]]
        if ka != kb:
            return f"{where}: keys {ka} != {kb}"
        for (k, va), (_, vb) in zip(a[1], b[1]):
            d = diff_value(va, vb, tol, f"{where}.{k}")
            if d:
                return d
        return None
    if isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            return f"{where}: {len(a)} elements != {len(b)}"
        for i, (va, vb) in enumerate(zip(a, b)):
            d = diff_value(va, vb, tol, f"{where}[{i}]")
            if d:
                return d
        return None
    if type(a) is not type(b) or a != b:
        return f"{where}: {a!r} != {b!r}"
    return None


def diff_file(pa, pb, args):
    with open(pa, "rb") as f:
        ba = f.read()
    with open(pb, "rb") as f:
        bb = f.read()
    try:
        ta, tb = ba.decode("utf-8"), bb.decode("utf-8")
    except UnicodeDecodeError:
        return None if ba == bb else "binary files differ"
    for r in args.replace:
        old, new = r.split("=", 1)
        ta = ta.replace(old, new)
    if args.ignore_dates and pa.endswith(".md"):
        ta = "\n".join(l for l in ta.split("\n") if not DATE.search(l))
        tb = "\n".join(l for l in tb.split("\n") if not DATE.search(l))
    sa, sb = segments(ta), segments(tb)
    if sa is None or sb is None:
        if ta == tb:
            return None
        la, lb = ta.split("\n"), tb.split("\n")
        for i, (x, y) in enumerate(zip(la, lb)):
            if x != y:
                return f"line {i + 1}: {x[:200]!r} != {y[:200]!r}"
        return f"{len(la)} lines != {len(lb)}"
    if len(sa) != len(sb):
        return f"{len(sa)} parts (JSON values and lines) != {len(sb)}"
    for i, ((ka, va), (kb, vb)) in enumerate(zip(sa, sb)):
        if ka != kb:
            return f"part {i + 1}: {ka} != {kb}"
        d = diff_value(va, vb, args.rel_tol, f"part {i + 1}") if ka == "json" else (
            None if va == vb else f"part {i + 1}: {va[:200]!r} != {vb[:200]!r}")
        if d:
            return d
    return None


def files_under(root):
    out = set()
    for d, _, names in os.walk(root):
        for n in names:
            out.add(os.path.relpath(os.path.join(d, n), root))
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("a")
    ap.add_argument("b")
    ap.add_argument("--replace", action="append", default=[], metavar="OLD=NEW")
    ap.add_argument("--rel-tol", type=float, default=0.0)
    ap.add_argument("--ignore-dates", action="store_true")
    args = ap.parse_args()
    fa, fb = files_under(args.a), files_under(args.b)
    bad = 0
    for f in sorted(fa | fb):
        if f not in fb or f not in fa:
            print(f"{f}: only in {args.a if f in fa else args.b}")
            bad += 1
            continue
        d = diff_file(os.path.join(args.a, f), os.path.join(args.b, f), args)
        if d:
            print(f"{f}: {d}")
            bad += 1
    n = len(fa | fb)
    print(f"{n - bad} of {n} files equal" + (f", {bad} differ" if bad else ""))
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
