#!/usr/bin/env python3
"""ctest batch_workflow: pipelines/batch/Snakefile end to end, locally.

    test_batch_workflow.py --gmnf build/bin/gmnf --source .

Three inputs made by `gmnf generate` (a scan with a known truth, a mesh, a
broken PLY) are run with --cores 2 and without --keep-going; summary.csv must
hold one row per input, the broken one `failed` with gmnf's error line. The
broken file is then fixed: a dry run must plan only its job (and the summary),
and the real rerun must leave the other inputs' status files untouched. Last,
two inputs that share a stem must get separate folders. Exits 77 (skipped)
when snakemake is not installed.
"""
import argparse
import csv
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time

SKIP = 77


def fail(message):
    print(f"FAIL: {message}")
    sys.exit(1)


def check(condition, message):
    if not condition:
        fail(message)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--gmnf", required=True)
    parser.add_argument("--source", required=True)
    parser.add_argument("--keep", action="store_true", help="keep the temporary folder")
    a = parser.parse_args()
    snakemake = shutil.which("snakemake")
    if not snakemake:
        print("skipped: snakemake is not installed (scripts/setup installs Debian's snakemake)")
        return SKIP
    gmnf = os.path.abspath(a.gmnf)
    source = os.path.abspath(a.source)
    check(os.access(gmnf, os.X_OK), f"gmnf not built: {gmnf}")
    snakefile = os.path.join(source, "pipelines", "batch", "Snakefile")
    root = tempfile.mkdtemp(prefix="gmnf_batch_test_")
    try:
        return run(root, gmnf, snakefile, snakemake)
    finally:
        if a.keep:
            print(f"kept {root}")
        else:
            shutil.rmtree(root, ignore_errors=True)


def generate(gmnf, *args):
    subprocess.run([gmnf, "generate", *args], check=True, stdout=subprocess.DEVNULL)


def snakemake_run(snakemake, snakefile, root, scans, out, gmnf, *extra):
    command = [snakemake, "-s", snakefile, "--cores", "2", "--directory", root, *extra,
               "--config", f"scans={scans}", f"out={out}", f"gmnf={gmnf}", f"truth={root}/truth"]
    env = dict(os.environ, OMP_WAIT_POLICY="passive")
    result = subprocess.run(command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env)
    return result.returncode, result.stdout


def read_summary(out):
    with open(os.path.join(out, "summary.csv"), newline="", encoding="utf-8") as f:
        return list(csv.DictReader(f))


def run(root, gmnf, snakefile, snakemake):
    scans, out = os.path.join(root, "scans"), os.path.join(root, "out")
    os.makedirs(scans)
    os.makedirs(os.path.join(root, "truth"))
    generate(gmnf, "fandisk", f"{root}/truth/fan.ply", "--faces", "800")
    generate(gmnf, "fandisk", f"{scans}/fan.pcd", "--faces", "800", "--points", "1500", "--noise", "0.002")
    generate(gmnf, "cube", f"{scans}/cube.off", "--faces", "300")
    with open(f"{scans}/broken.ply", "w") as f:  # the header promises a vertex the file does not hold
        f.write("ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nend_header\n1\n")
    with open(f"{scans}/notes.txt", "w") as f:  # not an input: unknown extension
        f.write("session notes\n")

    t0 = time.monotonic()
    code, log = snakemake_run(snakemake, snakefile, root, scans, out, gmnf)  # no --keep-going
    print(f"first run: {time.monotonic() - t0:.1f} s, exit {code}")
    check(code == 0, f"snakemake failed:\n{log}")
    rows = read_summary(out)
    by_input = {r["input"]: r for r in rows}
    check(len(rows) == 3 and set(by_input) == {"broken.ply", "cube.off", "fan.pcd"},
          f"want one row per input, got {[r['input'] for r in rows]}")
    broken = by_input["broken.ply"]
    check(broken["status"] == "failed", f"broken.ply: status {broken['status']}")
    check("broken.ply" in broken["error"] and "header" in broken["error"],
          f"broken.ply: error line is not gmnf's: {broken['error']!r}")
    check(broken["exit_code"] == "1", f"broken.ply: exit code {broken['exit_code']}")
    for name in ("cube.off", "fan.pcd"):
        row = by_input[name]
        check(row["status"] == "ok" and row["error"] == "", f"{name}: {row['status']} {row['error']!r}")
        check(int(row["faces"]) > 0 and row["method"] == "filters.guided", f"{name}: faces {row['faces']}")
        check(row["threads"] == "1" and float(row["peak_mem_mb"]) > 1 and float(row["seconds"]) > 0,
              f"{name}: threads {row['threads']}, memory {row['peak_mem_mb']}, time {row['seconds']}")
        check(os.path.isfile(os.path.join(out, name.rsplit(".", 1)[0], "report.json")), f"{name}: no run report")
    # A truth was given for fan only: its metrics are there, the cube's are empty.
    check(float(by_input["fan.pcd"]["denoised_error.mean_angle_deg"]) > 0, "fan.pcd: no metrics against its truth")
    check(by_input["cube.off"]["denoised_error.mean_angle_deg"] == "", "cube.off has metrics without a truth")
    check(os.path.isfile(os.path.join(out, "fan", "scan_denoised.ply")), "fan: no denoised mesh")
    with open(os.path.join(out, "summary.md"), encoding="utf-8") as f:
        md = f.read()
    check("3 inputs: 2 ok, 1 failed" in md and md.count("\n| ") == 4, "summary.md: not one row per input")
    with open(os.path.join(out, "summary.html"), encoding="utf-8") as f:
        page = f.read()
    check(page.count('<tr class="ok">') == 2 and page.count('<tr class="failed">') == 1,
          "summary.html: not one row per input with its status")
    for stem in ("cube", "fan"):
        check(f'href="{stem}/report.html"' in page and os.path.isfile(os.path.join(out, stem, "report.html")),
              f"summary.html: no link to {stem}'s report, or no report")
    leftovers = [os.path.join(d, n) for d, dirs, files in os.walk(out) for n in dirs + files
                 if n == ".partial" or ".tmp-" in n]
    check(not leftovers, f"temporary files left: {leftovers}")

    # Fix the broken input: only its job reruns.
    kept = {n: os.stat(os.path.join(out, n, "status.json")).st_mtime_ns for n in ("cube", "fan")}
    generate(gmnf, "icosphere", f"{scans}/broken.ply", "--faces", "300", "--points", "1200")
    code, log = snakemake_run(snakemake, snakefile, root, scans, out, gmnf, "-n")
    check(code == 0, f"dry run failed:\n{log}")
    planned = sorted(re.findall(r"wildcards: name=(\S+)", log))
    check(planned == ["broken"], f"after the fix, the dry run plans {planned}, want only broken")
    check(re.search(r"^summary\s+1\b", log, re.M) and re.search(r"^denoise\s+1\b", log, re.M),
          "dry run: job stats are not one denoise and one summary")
    code, log = snakemake_run(snakemake, snakefile, root, scans, out, gmnf)
    check(code == 0, f"rerun failed:\n{log}")
    rows = read_summary(out)
    check([r["status"] for r in rows] == ["ok"] * 3, f"after the fix: {[(r['input'], r['status']) for r in rows]}")
    for n, mtime in kept.items():
        check(os.stat(os.path.join(out, n, "status.json")).st_mtime_ns == mtime, f"{n} was redone")

    # Inputs sharing a stem get their own folders, named after the whole file name.
    shutil.copy(f"{root}/truth/fan.ply", f"{scans}/fan.ply")
    code, log = snakemake_run(snakemake, snakefile, root, scans, out, gmnf, "-n")
    check(code == 0, f"dry run with a shared stem failed:\n{log}")
    planned = sorted(re.findall(r"wildcards: name=(\S+)", log))
    check(planned == ["fan.pcd", "fan.ply"] and "share the stem 'fan'" in log,
          f"shared stem 'fan': planned {planned}")
    print(f"ok: 3 inputs, broken one failed with its error line, fix reran only it; {time.monotonic() - t0:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
