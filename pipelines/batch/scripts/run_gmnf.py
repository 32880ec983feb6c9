#!/usr/bin/env python3
"""One input of the batch workflow: runs `gmnf run` and records the outcome.

    run_gmnf.py --gmnf GMNF --pipeline P --input SCAN [--truth MESH] --threads N --status OUT/NAME/status.json

The folder of the status file is the input's folder. gmnf writes into
OUT/NAME/.partial/ (its files, report.json; its output in gmnf.log); the files
are then moved into OUT/NAME/ and status.json is written last, atomically
(temporary file + rename). This script exits 0 whenever it could record the
outcome, also when gmnf failed: the failure is data (status "failed", gmnf's
exit code and its last error line), so one broken input never stops the batch.
Interrupted (SIGINT, SIGTERM), it stops gmnf, removes .partial/ and writes no
status, so the job is incomplete and reruns.
"""
import argparse
import json
import os
import resource
import shutil
import signal
import socket
import subprocess
import sys
import time

PARTIAL = ".partial"


def atomic_write_text(path, text):
    tmp = f"{path}.tmp-{os.getpid()}"
    with open(tmp, "w", encoding="utf-8") as f:
        f.write(text)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


def last_error_line(log_path, exit_code):
    """gmnf's last `error:` line (without the 'gmnf: error: ' prefix), else its last line."""
    try:
        with open(log_path, encoding="utf-8", errors="replace") as f:
            lines = [line.strip() for line in f if line.strip()]
    except OSError:
        lines = []
    errors = [line for line in lines if line.startswith("gmnf: error:")] or [line for line in lines if "error:" in line]
    if errors:
        line = errors[-1]
        return line[len("gmnf: error: "):] if line.startswith("gmnf: error: ") else line
    if exit_code < 0:
        name = signal.Signals(-exit_code).name if -exit_code in signal.Signals._value2member_map_ else str(-exit_code)
        return f"gmnf was killed by signal {name}" + (" (out of memory?)" if name == "SIGKILL" else "")
    if lines:
        return lines[-1]
    return f"gmnf exited with code {exit_code} and printed nothing"


def clear_folder(folder):
    """Removes what an earlier run left in the input's folder (it belongs to this job)."""
    for entry in os.scandir(folder):
        if entry.is_dir(follow_symlinks=False):
            shutil.rmtree(entry.path)
        else:
            os.unlink(entry.path)


class Interrupted(Exception):
    pass


def on_signal(signum, _frame):
    raise Interrupted(signal.Signals(signum).name)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--gmnf", required=True)
    parser.add_argument("--pipeline", required=True)
    parser.add_argument("--input", required=True)
    parser.add_argument("--truth")
    parser.add_argument("--threads", type=int, required=True)
    parser.add_argument("--status", required=True)
    a = parser.parse_args()

    folder = os.path.dirname(os.path.abspath(a.status))
    os.makedirs(folder, exist_ok=True)
    clear_folder(folder)
    partial = os.path.join(folder, PARTIAL)
    os.makedirs(partial)
    report = os.path.join(partial, "report.json")
    log_path = os.path.join(partial, "gmnf.log")
    command = [a.gmnf, "run", a.pipeline, "--set", f"SCAN={a.input}", "--set", f"OUT={partial}",
               "--report", report, "--html", os.path.join(partial, "report.html")]
    if a.truth:
        command[3:3] = ["--set", f"TRUTH={a.truth}"]
    env = dict(os.environ, OMP_NUM_THREADS=str(a.threads))  # gmnf's threads: the job's threads
    env.setdefault("OMP_WAIT_POLICY", "passive")

    signal.signal(signal.SIGTERM, on_signal)
    signal.signal(signal.SIGINT, on_signal)
    process = None
    start = time.monotonic()
    try:
        with open(log_path, "w", encoding="utf-8") as log:
            try:
                process = subprocess.Popen(command, stdout=log, stderr=subprocess.STDOUT, env=env)
                exit_code = process.wait()
            except OSError as e:  # gmnf missing or not executable
                log.write(f"gmnf: error: cannot run {a.gmnf}: {e.strerror}\n")
                exit_code = 127
        seconds = time.monotonic() - start
    except Interrupted as e:
        if process is not None and process.poll() is None:
            process.terminate()
            try:
                process.wait(timeout=10)
            except subprocess.TimeoutExpired:
                process.kill()
                process.wait()
        shutil.rmtree(partial, ignore_errors=True)
        print(f"run_gmnf: interrupted ({e}); no status written for {a.input}", file=sys.stderr)
        return 130
    # ru_maxrss of the waited-for children (only gmnf): kilobytes on Linux.
    peak_mem_mb = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024.0

    for entry in os.listdir(partial):  # each rename is atomic; status.json comes last
        os.replace(os.path.join(partial, entry), os.path.join(folder, entry))
    os.rmdir(partial)
    has_report = os.path.isfile(os.path.join(folder, "report.json"))
    ok = exit_code == 0 and has_report
    status = {
        "input": os.path.basename(a.input),
        "path": os.path.abspath(a.input),
        "status": "ok" if ok else "failed",
        "exit_code": exit_code,
        "error": "" if ok else (last_error_line(os.path.join(folder, "gmnf.log"), exit_code)
                                if exit_code != 0 else "gmnf exited 0 but wrote no run report"),
        "seconds": round(seconds, 3),
        "peak_mem_mb": round(peak_mem_mb, 1),
        "threads": a.threads,
        "pipeline": a.pipeline,
        "truth": a.truth or "",
        "report": "report.json" if has_report else "",
        "log": "gmnf.log",
        "command": command,
        "host": socket.gethostname(),
        "slurm_job_id": os.environ.get("SLURM_JOB_ID", ""),
    }
    atomic_write_text(a.status, json.dumps(status, indent=2) + "\n")
    print(f"run_gmnf: {status['input']}: {status['status']}" + (f": {status['error']}" if not ok else ""),
          file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
