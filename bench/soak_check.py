#!/usr/bin/env python3
"""Checks the log of a long run (cdem run --log-every N) and plots it.

Once the last particle is in, the bed still forms: particles land and contacts grow, and
so do the arrays that hold them. So memory and pairs are judged over the last quarter of
the time after insertion, when the bed is settling:
  memory       the resident size grows by at most 2 % (or 8 MB, whichever is more);
  contact store  the stored pairs and the broad phase's cached pairs stay below 20 per
               particle throughout, and change by at most 2 % over that quarter (a leak
               grows without bound, a settling bed only compacts);
  energy       kinetic plus potential energy never exceeds its value at the end of
               insertion by more than 1 % of the largest kinetic energy seen (the contacts
               only dissipate; the springs' own energy, not counted, is far smaller).
Prints the peak memory and the wall time, writes soak.png beside the log, and exits 1 if a
check fails.
  bench/soak_check.py out/soak/spheres_20k/log.csv
"""
import csv
import os
import sys


def main(path):
    rows = [{k: float(v) for k, v in r.items()} for r in csv.DictReader(open(path))]
    if len(rows) < 8:
        sys.exit(f"{path}: only {len(rows)} rows; the run was too short to judge")
    n_final = rows[-1]["particles"]
    done = next((i for i, r in enumerate(rows) if r["pending"] == 0 and r["particles"] == n_final), None)
    if done is None or done > len(rows) - 5:
        sys.exit(f"{path}: insertion did not end long enough before the run did")
    after = rows[done:]
    failures = []

    rss0 = after[0]["rss_MB"]
    tail = after[len(after) * 3 // 4:]
    tail_lo, tail_hi = min(r["rss_MB"] for r in tail), max(r["rss_MB"] for r in tail)
    # Growth, not change: memory handed back (frame buffers, shrinking arrays) is no leak.
    growth = tail_hi - tail[0]["rss_MB"]
    allowed = max(0.02 * tail_hi, 8.0)
    if growth > allowed:
        failures.append(f"memory grew by {growth:.1f} MB over the last quarter (allowed {allowed:.1f})")
    for key in ("stored_pairs", "broad_phase_pairs"):
        peak = max(r[key] for r in after)
        if peak > 20 * n_final:
            failures.append(f"{key}: {peak:.0f} is over 20 per particle")
        lo, hi = min(r[key] for r in tail), max(r[key] for r in tail)
        if hi - lo > 0.02 * hi:
            failures.append(f"{key} changed by {100 * (hi - lo) / hi:.1f} % over the last quarter")

    energy = [r["kinetic_energy_J"] + r["potential_energy_J"] for r in after]
    ke_max = max(r["kinetic_energy_J"] for r in rows)
    rise = max(energy) - energy[0]
    if rise > 0.01 * ke_max:
        failures.append(f"energy rose by {rise:.3g} J after insertion (allowed {0.01 * ke_max:.3g} J)")

    peak_rss = max(r["rss_MB"] for r in rows)
    print(f"{path}: {n_final:.0f} particles, {rows[-1]['step']:.0f} steps, t = {rows[-1]['time_s']:.3f} s, "
          f"wall {rows[-1]['wall_s']:.0f} s; insertion ended at t = {after[0]['time_s']:.3f} s")
    print(f"  peak resident memory {peak_rss:.0f} MB ({rss0:.0f} MB at the end of insertion, "
          f"{tail_lo:.0f} to {tail_hi:.0f} MB over the last quarter from t = {tail[0]['time_s']:.3f} s)")
    print(f"  stored pairs {after[0]['stored_pairs']:.0f} -> {rows[-1]['stored_pairs']:.0f}, "
          f"broad-phase pairs {after[0]['broad_phase_pairs']:.0f} -> {rows[-1]['broad_phase_pairs']:.0f}, "
          f"touching {rows[-1]['touching_contacts']:.0f}")
    print(f"  kinetic + potential energy {energy[0]:.6g} J -> {energy[-1]:.6g} J (largest rise {rise:.3g} J)")
    plot(rows, os.path.join(os.path.dirname(path) or ".", "soak.png"))
    for f in failures:
        print("FAIL:", f)
    if failures:
        sys.exit(1)
    print("  all soak checks passed")


def plot(rows, out):
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("  (matplotlib missing: no plot)")
        return
    t = [r["time_s"] for r in rows]
    fig, ax = plt.subplots(2, 2, figsize=(10, 7), sharex=True)
    ax[0][0].plot(t, [r["rss_MB"] for r in rows])
    ax[0][0].set_ylabel("resident memory (MB)")
    ax[0][1].plot(t, [r["stored_pairs"] for r in rows], label="stored pairs")
    ax[0][1].plot(t, [r["broad_phase_pairs"] for r in rows], label="broad-phase pairs")
    ax[0][1].plot(t, [r["touching_contacts"] for r in rows], label="touching")
    ax[0][1].legend()
    ax[0][1].set_ylabel("pairs")
    ax[1][0].plot(t, [r["kinetic_energy_J"] + r["potential_energy_J"] for r in rows])
    ax[1][0].set_ylabel("kinetic + potential energy (J)")
    ax[1][1].semilogy(t, [max(r["kinetic_energy_J"], 1e-12) for r in rows])
    ax[1][1].set_ylabel("kinetic energy (J)")
    for a in ax[1]:
        a.set_xlabel("t (s)")
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    print(f"  plot: {out}")


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
