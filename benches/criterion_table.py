#!/usr/bin/env python3
"""Print the criterion results of `cargo bench -p gaitcal --bench pipeline` as a markdown table
of throughput (million samples per second, from the mean time) at each rate."""

import json
import pathlib
import sys

ROOT = pathlib.Path(__file__).resolve().parents[1] / "target" / "criterion"


def main():
    rows = {}
    for bench in sorted(ROOT.glob("*/**/new/benchmark.json")):
        meta = json.loads(bench.read_text())
        est = json.loads((bench.parent / "estimates.json").read_text())
        elements = (meta.get("throughput") or {}).get("Elements")
        if not elements:
            continue
        group, function, value = meta["group_id"], meta.get("function_id") or "", meta.get("value_str") or ""
        seconds = est["mean"]["point_estimate"] * 1e-9
        name = f"{group} / {function}" if function else group
        rows.setdefault(name, {})[value] = (elements / seconds / 1e6, seconds)
    if not rows:
        sys.exit("no criterion results: run `cargo bench -p gaitcal --bench pipeline` first")
    rates = ["1000", "500", "200", "100"]
    print("| bench | " + " | ".join(f"{r} Hz" for r in rates) + " |")
    print("|---|" + "---|" * len(rates))
    for name, by_rate in rows.items():
        cells = []
        for r in rates:
            v = by_rate.get(r) or by_rate.get(r + ".0")
            cells.append(f"{v[0]:,.0f} M/s ({v[1] * 1e6:,.1f} µs)" if v else "–")
        print(f"| {name} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
