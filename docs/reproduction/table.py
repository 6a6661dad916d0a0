"""Reads `decotune simulate --json` documents, one after the other, and prints a Markdown table."""
import json
import sys


def f(v, spec="{:.3f}"):
    return "-" if v is None else spec.format(v)


text = sys.stdin.read()
decoder = json.JSONDecoder()
rows, at = [], 0
while text[at:].strip():
    at += len(text[at:]) - len(text[at:].lstrip())
    row, at = decoder.raw_decode(text, at)
    rows.append(row)
print("| seed | GPS error RMS (m) | corrector error RMS / max (m) | per axis x, y, z RMS (m) "
      "| Kalman RMS (m) | tracking RMS (m) | uncertainty error RMS (N) | clamped steps |")
print("|---|---|---|---|---|---|---|---|")
for r in rows:
    m = r["metrics"]
    c = m["channels"]
    axes = ", ".join(f(c[a]["estimate_error_rms"]) for a in ("x", "y", "z"))
    print("| {} | {} | {} / {} | {} | {} | {} | {} | {} |".format(
        r["seed"], f(m["gps_error_rms"], "{:.1f}"), f(m["position_error_rms"]),
        f(m["position_error_max"]), axes, f(m["baseline_position_error_rms"], "{:.1f}"),
        f(m["tracking_error_rms"]), f(m["uncertainty_error_rms"]), m["saturated_steps"]))
