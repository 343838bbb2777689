#!/usr/bin/env python3
"""Self-test of tools/plot: writes small synthetic wavecat CSVs (simulate, sweep, optimise) into
a temporary directory, runs tools/plot on each in a subprocess and checks that the expected PNG
files are written and start with the PNG signature, and that missing, empty and unrecognised
files give exit status 1 with a one-line message on stderr. Exits non-zero on any failure.

Usage: python3 tools/plot_selftest.py [-v]   (from any directory; needs only the standard library,
tools/plot itself needs matplotlib)
"""

import math
import os
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.realpath(__file__))
PLOT = os.path.join(HERE, "plot")
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
VERBOSE = "-v" in sys.argv[1:]
failures = []


def check(cond, what):
    if VERBOSE or not cond:
        print(("ok    " if cond else "FAIL  ") + what)
    if not cond:
        failures.append(what)
    return cond


def run(*args):
    env = dict(os.environ)
    env.setdefault("MPLBACKEND", "Agg")
    return subprocess.run([sys.executable, PLOT] + list(args), capture_output=True, text=True,
                          timeout=300, env=env)


def write(path, text):
    with open(path, "w", encoding="utf-8") as f:
        f.write(text)
    return path


def is_png(path):
    try:
        with open(path, "rb") as f:
            head = f.read(8)
        return head == PNG_SIGNATURE and os.path.getsize(path) > 100
    except OSError:
        return False


def expect_pngs(csv_path, outdir, suffixes, extra_args=()):
    """Runs tools/plot and checks <stem>_<suffix>.png for each suffix."""
    name = os.path.basename(csv_path)
    r = run(csv_path, *extra_args)
    if not check(r.returncode == 0, "%s: exit 0 (got %d; stderr: %s)"
                 % (name, r.returncode, r.stderr.strip()[-500:])):
        return
    printed = [ln for ln in r.stdout.splitlines() if ln.strip()]
    stem = name[:-4]
    for suf in suffixes:
        p = os.path.join(outdir, "%s_%s.png" % (stem, suf))
        check(is_png(p), "%s: %s is a non-empty PNG" % (name, os.path.basename(p)))
        check(any(os.path.realpath(q) == os.path.realpath(p) for q in printed),
              "%s: %s is printed" % (name, os.path.basename(p)))
    for q in printed:
        check(os.path.isfile(q), "%s: printed path %s exists" % (name, q))


def expect_error(path, what):
    r = run(path)
    lines = r.stderr.strip().splitlines()
    check(r.returncode == 1, "%s: exit status 1 (got %d)" % (what, r.returncode))
    check(len(lines) == 1 and lines[0].strip() != "",
          "%s: one stderr line (got %d: %r)" % (what, len(lines), r.stderr[-300:]))
    check(r.stdout.strip() == "", "%s: nothing on stdout" % what)


# ----------------------------------------------------------------------------------------------
# synthetic files

SIM_HEADER = ("t_s,x_m,u_mps,z_m,theta_deg,phi1_deg,phi2_deg,T1_N,T2_N,R_hull_N,hinge1_fx_N,"
              "hinge1_fz_N,hinge2_fx_N,hinge2_fz_N,eta_cg_m,alpha1_deg,alpha2_deg")


def simulate_csv(path):
    lines = ["# wavecat simulate: H=0.25 m, lambda=8 m, heading=head, theory=airy, dt=0.02 s",
             SIM_HEADER]
    te = 1.6  # encounter period, s
    x = 0.0
    for i in range(1501):  # 30 s
        t = 0.02 * i
        w = 2 * math.pi / te
        ramp = min(1.0, t / 5.0)
        u = 0.7 * (1 - math.exp(-t / 6.0)) + 0.03 * math.sin(2 * w * t)
        x += 0.02 * u
        eta = 0.125 * ramp * math.sin(w * t)
        z = 0.1 * ramp * math.sin(w * t - 0.3)
        th = 4 * ramp * math.cos(w * t)
        p1, p2 = 15 * ramp * math.sin(w * t + 0.5), 15 * ramp * math.sin(w * t - 0.8)
        t1 = 20 * ramp + 40 * ramp * math.sin(2 * w * t) ** 2
        t2 = 15 * ramp + 35 * ramp * math.sin(2 * w * t + 1) ** 2
        rh = 30 * ramp + 150 * ramp * math.sin(w * t)
        vals = [t, x, u, z, th, p1, p2, t1, t2, rh, -10, 50, -8, 40, eta, p1 / 3, p2 / 3]
        lines.append(",".join("%.9g" % v for v in vals))
    write(path, "\n".join(lines) + "\n")


SWEEP_RESULTS = ("velocity_mean_mps,thrust_total_mean_N,thrust_foil1_mean_N,thrust_foil2_mean_N,"
                 "hull_resistance_mean_N,heave_amplitude_m,pitch_amplitude_deg,"
                 "foil1_angle_min_deg,foil1_angle_max_deg,foil2_angle_min_deg,"
                 "foil2_angle_max_deg,wave_period_s,encounter_period_s,steady,time_to_steady_s,"
                 "constraint_residual_max_m,simulated_time_s,steps,rhs_evaluations,wall_time_ms,"
                 "in_calibration_range,status,message")


def sweep_row(case, h, lam, heading, params, v, status="ok", message="", in_cal=""):
    res = [v, 60 * h / 0.25, 35 * h / 0.25, 25 * h / 0.25, 58 * h / 0.25, 0.1, 4, -15, 15, -15,
           15, 2.26, 1.5, 1, 40, 1e-9, 120, 6000, 24000, 35.0]
    cells = [str(case), "%g" % h, "%g" % lam, heading] + ["%g" % p for p in params]
    cells += ["%.6g" % r if status == "ok" else "" for r in res]
    cells += [in_cal, status, '"%s"' % message if "," in message else message]
    return ",".join(cells)


def sweep_map_csv(path):
    """3 x 3 (H, lambda) grid in head seas, one failed case, no parameter columns."""
    lines = ["# wavecat sweep: --wave-height 0.15,0.2,0.25 --wavelength 6,8,10 --heading head",
             "case,wave_height_m,wavelength_m,heading," + SWEEP_RESULTS]
    k = 0
    for h in (0.15, 0.2, 0.25):
        for lam in (6, 8, 10):
            k += 1
            v = 0.2 + 4 * (h - 0.15) - 0.02 * (lam - 6)
            # H = 0.25 m outside the calibration envelope: the map outlines the rest.
            lines.append(sweep_row(k, h, lam, "head", [], v, in_cal="0" if h > 0.2 else "1"))
    lines.append(sweep_row(k + 1, 0.3, 12, "head", [], 0, "diverged",
                           "simulation diverged at t = 3.2 s, foil #1"))
    write(path, "\n".join(lines) + "\n")


def sweep_two_headings_csv(path):
    """2 x 2 grid in each of two headings, with a weight column (--sea-states) and a constant
    parameter column, laid out as wavecat sweep writes them."""
    lines = ["# wavecat sweep: --vary foil1.span=1.1 --sea-states seas.csv",
             "case,wave_height_m,wavelength_m,heading,weight,foil1.span," + SWEEP_RESULTS]
    k = 0
    for hd in ("head", "following"):
        for h in (0.2, 0.25):
            for lam in (6, 8):
                k += 1
                lines.append(sweep_row(k, h, lam, hd, [0.25, 1.1], 0.5 + h - 0.01 * lam
                                       + (0.1 if hd == "head" else 0)))
    write(path, "\n".join(lines) + "\n")


def sweep_param_csv(path):
    """One varied parameter, two wave heights, one wavelength."""
    lines = ["# wavecat sweep: --vary foil1.stiffness=30,100,300 --wave-height 0.2,0.25 "
             "--wavelength 8 --heading head",
             "case,wave_height_m,wavelength_m,heading,foil1.stiffness," + SWEEP_RESULTS]
    k = 0
    for h in (0.2, 0.25):
        for s in (30, 100, 300):
            k += 1
            lines.append(sweep_row(k, h, 8, "head", [s], 0.4 + 2 * (h - 0.2)
                                   + 0.1 * math.log10(s / 30)))
    write(path, "\n".join(lines) + "\n")


def sweep_param_many_csv(path):
    """One varied parameter over a 5 x 5 (H, lambda) scatter: 25 lines, drawn without a legend
    (coloured by H, with the mean over the sea states)."""
    lines = ["# wavecat sweep: --vary foil1.x=0.4,0.8 --wave-height 0.1:0.3:0.05 "
             "--wavelength 6:10:1 --heading head",
             "case,wave_height_m,wavelength_m,heading,foil1.x," + SWEEP_RESULTS]
    k = 0
    for x in (0.4, 0.8):
        for h in (0.1, 0.15, 0.2, 0.25, 0.3):
            for lam in (6, 7, 8, 9, 10):
                k += 1
                if x == 0.8 and h == 0.3 and lam == 10:  # one failed case: not in the mean
                    lines.append(sweep_row(k, h, lam, "head", [x], 0, "diverged", "test"))
                else:
                    lines.append(sweep_row(k, h, lam, "head", [x], 3 * h - 0.02 * lam - 0.2 * x))
    write(path, "\n".join(lines) + "\n")


def optimise_csv(path, names):
    lines = ["# wavecat optimise: objective=velocity_mean_mps (maximise), H=0.25 m, lambda=8 m",
             "evaluation,objective,best_objective,feasible," + ",".join(names)]
    best = -math.inf
    for i in range(1, 25):
        xs = [0.2 + 0.05 * ((i * (3 + j * 4)) % 17) for j in range(len(names))]
        obj = 1.0 - sum((x - 0.6) ** 2 for x in xs)
        feasible = i % 7 != 0
        if feasible:
            best = max(best, obj)
        lines.append(",".join(["%d" % i, "%.6g" % obj, "%.6g" % best if best > -math.inf else "",
                               "1" if feasible else "0"] + ["%.6g" % x for x in xs]))
    write(path, "\n".join(lines) + "\n")


# ----------------------------------------------------------------------------------------------

BALANCE_HEADER = ("tow_speed_mps,velocity_mean_mps,thrust_total_mean_N,thrust_foil1_mean_N,"
                  "thrust_foil2_mean_N,hull_resistance_mean_N,net_force_N,steady,status,message")


def balance_csv(path):
    """A towed curve with two stable equilibria and one failed speed, as wavecat balance writes."""
    lines = ["# wavecat balance: H=0.15 m, lambda=8 m, heading=head", BALANCE_HEADER]
    for i in range(13):
        v = 0.1 * i
        ts = 10 + 30 * math.exp(-((v - 0.6) / 0.2) ** 2)
        rh = 40 * v * v + 6
        st, msg = ("failed", '"simulation diverged at t = 3 s"') if i == 5 else ("ok", "")
        vals = ["%g" % v] + (["%.6g" % x for x in (v, ts, ts * 0.7, ts * 0.3, rh, ts - rh)] + ["1"]
                             if st == "ok" else [""] * 7)
        lines.append(",".join(vals + [st, msg]))
    lines += ["# equilibrium 0.28 m/s stable slope -60 N s/m",
              "# equilibrium 0.95 m/s stable slope -80 N s/m"]
    write(path, "\n".join(lines) + "\n")


def sweep_design_csv(path):
    """Two varied parameters (foil positions) at one sea state: a design map over them."""
    lines = ["# wavecat sweep: --vary foil1.x=0.2,0.5,0.8 --vary foil2.x=3.2,3.5 --wave-height 0.25 "
             "--wavelength 8 --heading head",
             "case,wave_height_m,wavelength_m,heading,foil1.x,foil2.x," + SWEEP_RESULTS]
    k = 0
    for a in (0.2, 0.5, 0.8):
        for b in (3.2, 3.5):
            lines.append(sweep_row(k, 0.25, 8, "head", [a, b], 0.9 - 0.3 * a + 0.1 * (b - 3.2)))
            k += 1
    write(path, "\n".join(lines) + "\n")


def sweep_seastates_design_csv(path):
    """A --sea-states sweep (three scattered sea states with weights) over two foil positions:
    a design map per sea state plus the weighted mean, and no sparse (H, lambda) maps."""
    lines = ["# wavecat sweep: --vary foil1.x=0.3,0.5 --vary foil2.x=3.3,3.6 --sea-states ss.csv",
             "case,wave_height_m,wavelength_m,heading,weight,foil1.x,foil2.x," + SWEEP_RESULTS]
    k = 0
    for a in (0.3, 0.5):
        for b in (3.3, 3.6):
            for h, lam, w in ((0.2, 8, 1), (0.25, 6, 2), (0.3, 10, 1)):
                cells = sweep_row(k, h, lam, "head", [a, b], 0.5 + h - 0.2 * a + 0.1 * b).split(",")
                cells.insert(4, "%g" % w)  # the weight column after the heading
                lines.append(",".join(cells))
                k += 1
    write(path, "\n".join(lines) + "\n")


def main():
    if not os.path.isfile(PLOT):
        print("FAIL  %s not found" % PLOT)
        return 1
    with tempfile.TemporaryDirectory(prefix="wavecat_plot_selftest_") as d:
        out = os.path.join(d, "figures")

        p = os.path.join(d, "sim.csv")
        simulate_csv(p)
        expect_pngs(p, d, ["velocity", "thrust", "resistance", "heave", "pitch", "foil_angles"])

        # All or nothing: with one figure's name taken by a directory, no figure of the set is
        # written and no temporary is left (the first three PNGs stayed behind; session-23 probe).
        half = os.path.join(d, "half")
        os.makedirs(os.path.join(half, "sim_heave.png"))
        r = run(p, "--out", half)
        check(r.returncode == 1 and len(r.stderr.strip().splitlines()) == 1,
              "a figure name taken by a directory: exit 1, one line (got %d: %s)" % (r.returncode, r.stderr.strip()))
        check(sorted(os.listdir(half)) == ["sim_heave.png"],
              "a failed set leaves no figures or temporaries (found %s)" % sorted(os.listdir(half)))

        p = os.path.join(d, "sweep_map.csv")
        sweep_map_csv(p)
        expect_pngs(p, out, ["speed_map", "thrust_map", "resistance_map"], ["--out", out])

        p = os.path.join(d, "sweep_headings.csv")
        sweep_two_headings_csv(p)
        expect_pngs(p, d, ["speed_map_head", "speed_map_following"])

        p = os.path.join(d, "sweep_param.csv")
        sweep_param_csv(p)
        expect_pngs(p, d, ["param_foil1.stiffness", "speed_vs_height"])

        p = os.path.join(d, "sweep_param_many.csv")
        sweep_param_many_csv(p)
        expect_pngs(p, d, ["param_foil1.x", "speed_map_foil1.x=0.4"])

        p = os.path.join(d, "sweep_design.csv")
        sweep_design_csv(p)
        expect_pngs(p, d, ["design_foil1.x_foil2.x"])

        p = os.path.join(d, "sweep_seas_design.csv")
        sweep_seastates_design_csv(p)
        expect_pngs(p, d, ["design_foil1.x_foil2.x_weighted_mean", "design_foil1.x_foil2.x_H0.25_L6_head"])
        made = [f for f in os.listdir(d) if f.startswith("sweep_seas_design_speed_map")]
        check(not made, "sea-states sweep: no sparse (H, lambda) maps (got %s)" % made)

        p = os.path.join(d, "opt2.csv")
        optimise_csv(p, ["foil1.x", "foil2.x"])
        expect_pngs(p, out, ["convergence", "samples"], ["--out", out])

        p = os.path.join(d, "opt1.csv")
        optimise_csv(p, ["foil1.stiffness"])
        expect_pngs(p, d, ["convergence", "samples"])

        p = os.path.join(d, "bal.csv")
        balance_csv(p)
        expect_pngs(p, d, ["balance"])
        expect_error(write(os.path.join(d, "bal_empty.csv"),
                           "# wavecat balance: H=0.2 m\n" + BALANCE_HEADER + "\n"),
                     "balance CSV without rows")

        expect_error(write(os.path.join(d, "other.csv"), "a,b\n1,2\n"), "unrecognised file")
        expect_error(write(os.path.join(d, "empty.csv"), ""), "empty file")
        expect_error(write(os.path.join(d, "header_only.csv"),
                           "# wavecat simulate: H=0.25 m\n" + SIM_HEADER + "\n"),
                     "simulate CSV without rows")
        expect_error(write(os.path.join(d, "validate.csv"), "# wavecat validate\nx,y\n1,2\n"),
                     "validate CSV")
        expect_error(os.path.join(d, "does_not_exist.csv"), "missing file")
        expect_error(write(os.path.join(d, "summary.csv"),
                           "# wavecat sweep summary: weighted mean speed per design over 2 sea states\n"
                           "design,foil1.x,weighted_mean_speed_mps,failed_sea_states\n0,0.4,0.68,0\n"),
                     "sweep --summary table")

    if failures:
        print("plot_selftest: %d check(s) failed" % len(failures))
        return 1
    print("plot_selftest: all checks passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
