#!/usr/bin/env python3
"""Plots a soak run's RSS samples (CSV: wall_s, rss_kib, cpu_s) as a plain SVG and prints
the start, end and peak RSS and the least-squares slope, over the whole run and after the
first tenth (the warm-up: allocator pools and DDS caches filling).

    plot_rss.py RSS.csv OUT.svg "title"

No plotting library: the SVG is written directly, so the script runs on a bare Python 3.
"""
import csv
import sys


def slope(xs, ys):
    n = len(xs)
    mx, my = sum(xs) / n, sum(ys) / n
    sxx = sum((x - mx) ** 2 for x in xs)
    return sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sxx if sxx > 0 else 0.0


def nice_step(span, ticks=6):
    raw = span / ticks
    mag = 10 ** len(str(int(raw))) / 10 if raw >= 1 else 1
    for m in (1, 2, 5, 10):
        if raw <= m * mag:
            return m * mag
    return 10 * mag


def main():
    src, dst, title = sys.argv[1], sys.argv[2], sys.argv[3]
    with open(src) as f:
        rows = [(float(r["wall_s"]), float(r["rss_kib"]) / 1024.0) for r in csv.DictReader(f)]
    t = [r[0] for r in rows]
    mib = [r[1] for r in rows]
    warm = len(t) // 10
    s_all = slope(t, mib) * 60.0
    s_after = slope(t[warm:], mib[warm:]) * 60.0
    stats = {
        "samples": len(t),
        "wall_s": round(t[-1], 1),
        "start_mib": round(mib[0], 2),
        "end_mib": round(mib[-1], 2),
        "max_mib": round(max(mib), 2),
        "min_after_warmup_mib": round(min(mib[warm:]), 2),
        "slope_mib_per_min": round(s_all, 4),
        "slope_after_warmup_mib_per_min": round(s_after, 4),
    }
    print(stats)

    w, h, left, right, top, bottom = 760, 380, 70, 20, 40, 50
    pw, ph = w - left - right, h - top - bottom
    x_max = t[-1] if t[-1] > 0 else 1.0
    y_lo = 0.0
    y_hi = max(mib) * 1.15
    x_step, y_step = nice_step(x_max), nice_step(y_hi)

    def px(x):
        return left + pw * x / x_max

    def py(y):
        return top + ph * (1 - (y - y_lo) / (y_hi - y_lo))

    out = [
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" '
        f'font-family="sans-serif" font-size="12">',
        f'<rect width="{w}" height="{h}" fill="white"/>',
        f'<text x="{w / 2}" y="22" text-anchor="middle" font-size="14">{title}</text>',
    ]
    x = 0.0
    while x <= x_max + 1e-9:
        out.append(f'<line x1="{px(x):.1f}" y1="{top}" x2="{px(x):.1f}" y2="{top + ph}" stroke="#ddd"/>')
        out.append(f'<text x="{px(x):.1f}" y="{top + ph + 16}" text-anchor="middle">{x:g}</text>')
        x += x_step
    y = 0.0
    while y <= y_hi + 1e-9:
        out.append(f'<line x1="{left}" y1="{py(y):.1f}" x2="{left + pw}" y2="{py(y):.1f}" stroke="#ddd"/>')
        out.append(f'<text x="{left - 6}" y="{py(y) + 4:.1f}" text-anchor="end">{y:g}</text>')
        y += y_step
    out.append(f'<rect x="{left}" y="{top}" width="{pw}" height="{ph}" fill="none" stroke="black"/>')
    pts = " ".join(f"{px(a):.1f},{py(b):.1f}" for a, b in zip(t, mib))
    out.append(f'<polyline points="{pts}" fill="none" stroke="#1f77b4" stroke-width="1.5"/>')
    out.append(f'<text x="{left + pw / 2}" y="{h - 12}" text-anchor="middle">wall-clock time (s)</text>')
    out.append(
        f'<text x="16" y="{top + ph / 2}" text-anchor="middle" '
        f'transform="rotate(-90 16 {top + ph / 2})">VmRSS (MiB)</text>'
    )
    note = (
        f"start {stats['start_mib']} MiB, end {stats['end_mib']} MiB, peak {stats['max_mib']} MiB; "
        f"slope after the first tenth {stats['slope_after_warmup_mib_per_min']:+.4f} MiB/min"
    )
    out.append(f'<text x="{left + 8}" y="{top + 16}">{note}</text>')
    out.append("</svg>")
    with open(dst, "w") as f:
        f.write("\n".join(out) + "\n")


if __name__ == "__main__":
    main()
