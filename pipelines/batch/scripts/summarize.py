#!/usr/bin/env python3
"""The batch summary: every input's status.json (and its run report) -> one CSV, one Markdown table
and one HTML page.

    summarize.py --csv OUT/summary.csv --md OUT/summary.md [--html OUT/summary.html] OUT/*/status.json

Exactly one row per status file, in the order given. Columns: input, status
(ok or failed), error (empty when ok, else gmnf's error line), faces (of the
last stage that reports faces), method (the denoising stage), the options given
to it (or its defaults) and the values it chose (chosen_<name>), the metrics of
every filters.evaluate stage
(<tag>.<metric>, the metrics named in config summary_metrics; only where a truth is known),
seconds, peak_mem_mb, then threads and exit_code. The HTML page has the same
table, failed rows marked, each input linked to its own report.html (gmnf run
--html). Every file is written atomically (temporary file + rename). Used by the
Snakefile's summary rule.
"""
import argparse
import csv
import html
import io
import json
import os

DEFAULT_OPTIONS = ["normal_iterations", "vertex_iterations", "sigma_r", "sigma_s", "radius", "vertex_update"]
DEFAULT_CHOSEN = ["normal_iterations_run", "auto_sigma_r", "radius", "sigma_s_first"]
DEFAULT_METRICS = ["mean_angle_deg", "d_mean_rel", "d_max_rel", "flipped_faces"]
NOT_DENOISERS = {"filters.normals", "filters.triangulate", "filters.evaluate", "filters.noise", "filters.scan",
                 "filters.generate"}


def text(value):
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return f"{value:.6g}"
    return str(value)


def denoiser(report):
    """The last stage that changes the mesh: not a reader, writer, normals, triangulation, evaluation, noise."""
    found = None
    for stage in report.get("stages", []):
        kind = stage.get("type", "")
        if kind.startswith("filters.") and kind not in NOT_DENOISERS:
            found = stage
    return found


def row_of(status_path, options, chosen, metric_names):
    with open(status_path, encoding="utf-8") as f:
        status = json.load(f)
    row = {"input": status["input"], "status": status["status"], "error": status.get("error", "")}
    metrics = {}
    report_name = status.get("report")
    if report_name:
        with open(os.path.join(os.path.dirname(status_path), report_name), encoding="utf-8") as f:
            report = json.load(f)
        for stage in report.get("stages", []):
            if "faces" in stage.get("parameters", {}):
                row["faces"] = stage["parameters"]["faces"]
        stage = denoiser(report)
        if stage:
            row["method"] = stage["type"]
            for name in options:
                if name in stage.get("options", {}):
                    row[name] = stage["options"][name]
            for name in chosen:
                if name in stage.get("parameters", {}):
                    row[f"chosen_{name}"] = stage["parameters"][name]
        for label, values in report.get("metrics", {}).items():
            for key in metric_names:
                if key in values and not isinstance(values[key], (dict, list)):
                    metrics[f"{label}.{key}"] = values[key]
    row.update(metrics)
    row["seconds"] = status.get("seconds")
    row["peak_mem_mb"] = status.get("peak_mem_mb")
    row["threads"] = status.get("threads")
    row["exit_code"] = status.get("exit_code")
    return row, list(metrics)


def atomic_write(path, content):
    tmp = f"{path}.tmp-{os.getpid()}"
    with open(tmp, "w", encoding="utf-8", newline="") as f:
        f.write(content)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


def markdown_cell(value):
    return text(value).replace("|", "\\|").replace("\n", " ")


def html_page(rows, columns, links):
    """The summary as one self-contained page; links[i]: row i's report.html relative to the page, or None."""
    ok = sum(1 for r in rows if r["status"] == "ok")
    head = "".join(f"<th>{html.escape(c)}</th>" for c in columns)
    body = []
    for row, link in zip(rows, links):
        cells = []
        for c in columns:
            value = html.escape(text(row.get(c)))
            if c == "input" and link:
                value = f'<a href="{html.escape(link, quote=True)}">{value}</a>'
            cells.append(f"<td>{value}</td>")
        body.append(f'<tr class="{"ok" if row["status"] == "ok" else "failed"}">{"".join(cells)}</tr>')
    return ("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>gmnf batch summary</title>"
            "<style>body{font-family:sans-serif;margin:24px}table{border-collapse:collapse;font-size:13px}"
            "th,td{border:1px solid #ccc;padding:3px 6px;text-align:left}th{background:#f0f0f0}"
            "tr.failed td{background:#fde8e8}</style></head><body>"
            f"<h1>Batch summary</h1><p>{len(rows)} inputs: {ok} ok, {len(rows) - ok} failed. "
            "Each input links to its own report (pipeline, metrics, renders); its files and gmnf.log are in its "
            f"folder.</p><table><thead><tr>{head}</tr></thead><tbody>{''.join(body)}</tbody></table></body></html>\n")


def write_summary(status_paths, csv_path, md_path, options=None, chosen=None, metrics=None, html_path=None):
    """Writes the tables (and the page with html_path); returns the counts {'inputs', 'ok', 'failed'}."""
    options = DEFAULT_OPTIONS if options is None else list(options)
    chosen = DEFAULT_CHOSEN if chosen is None else list(chosen)
    metric_names = DEFAULT_METRICS if metrics is None else list(metrics)
    rows, metric_columns = [], []
    for path in status_paths:
        row, metrics = row_of(path, options, chosen, metric_names)
        rows.append(row)
        metric_columns += [m for m in metrics if m not in metric_columns]
    fixed = ["input", "status", "error", "faces", "method"] + options + [f"chosen_{c}" for c in chosen]
    columns = fixed + metric_columns + ["seconds", "peak_mem_mb", "threads", "exit_code"]

    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(columns)
    for row in rows:
        writer.writerow([text(row.get(c)) for c in columns])
    atomic_write(csv_path, buffer.getvalue())

    ok = sum(1 for r in rows if r["status"] == "ok")
    lines = ["# Batch summary", "",
             f"{len(rows)} inputs: {ok} ok, {len(rows) - ok} failed. Written by pipelines/batch/Snakefile; "
             "each input's files, run report and gmnf.log are in its own folder.", "",
             "| " + " | ".join(columns) + " |", "|" + "---|" * len(columns)]
    for row in rows:
        lines.append("| " + " | ".join(markdown_cell(row.get(c)) for c in columns) + " |")
    atomic_write(md_path, "\n".join(lines) + "\n")
    if html_path:
        page_dir = os.path.dirname(os.path.abspath(html_path))
        links = []
        for path in status_paths:
            report = os.path.join(os.path.dirname(os.path.abspath(path)), "report.html")
            links.append(os.path.relpath(report, page_dir) if os.path.isfile(report) else None)
        atomic_write(html_path, html_page(rows, columns, links))
    return {"inputs": len(rows), "ok": ok, "failed": len(rows) - ok}


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--csv", required=True)
    parser.add_argument("--md", required=True)
    parser.add_argument("--html")
    parser.add_argument("status", nargs="+")
    a = parser.parse_args()
    counts = write_summary(a.status, a.csv, a.md, html_path=a.html)
    print(f"{counts['inputs']} inputs, {counts['ok']} ok, {counts['failed']} failed")


if __name__ == "__main__":
    main()
