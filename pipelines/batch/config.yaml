# Defaults of the batch workflow (pipelines/batch/Snakefile); override any key
# on the command line: snakemake ... --config scans=DIR out=DIR key=value.
# Relative paths are taken from the working directory (run from the project
# root); a relative path that does not exist there is looked up in the project
# root, so the defaults below work from any folder. See docs/batch.md.

# Required: the folder of inputs (not searched recursively) and the output folder.
scans: ""
out: ""

# Which files of `scans` are inputs: a shell pattern on the file name
# (e.g. "site3_*.pcd"); only extensions gmnf reads are taken
# (scans: pcd xyz ply; meshes: obj off stl, and ply files that have faces).
pattern: "*"

# The gmnf executable; empty: build/bin/gmnf of this project if it exists,
# else gmnf on PATH.
gmnf: ""

# Pipelines run with --set SCAN=<input> --set OUT=<its folder>: for point
# clouds, for meshes, and for each when a ground truth is known (then also
# --set TRUTH=<truth mesh>).
pipeline: pipelines/scan_denoise.yaml
mesh_pipeline: pipelines/batch/mesh_denoise.yaml
truth_pipeline: pipelines/batch/scan_denoise_truth.yaml
mesh_truth_pipeline: pipelines/batch/mesh_denoise_truth.yaml

# Optional folder of ground-truth meshes: <truth>/<input stem>.{ply,obj,off,stl}.
# Inputs with a truth there run the truth pipelines; the summary gets their metrics.
truth: ""

# Requests per input, from its size in MB (what Slurm is asked for; locally,
# threads are capped by --cores). Measured on this project's 2-core machine:
# a 2.4 MB binary PCD of 200,000 points peaks at 390 MB in 45 s on 2 threads.
threads_min: 1
threads_max: 8
threads_per_mb: 1          # threads = clamp(1 + threads_per_mb * MB, threads_min, threads_max)
mem_mb_base: 500           # mem_mb = (base + per_mb * MB) * attempt
mem_mb_per_mb: 300
runtime_base: 10           # minutes: runtime = (base + per_mb * MB) * attempt
runtime_per_mb: 5

# Columns of the summary besides input, status, error, faces, metrics, time and
# memory: options of the denoising stage as run (given or default) and values
# it chose (written as chosen_<name>).
summary_options: [normal_iterations, vertex_iterations, sigma_r, sigma_s, radius, vertex_update]
summary_chosen: [normal_iterations_run, auto_sigma_r, radius, sigma_s_first]
# Metrics of every filters.evaluate stage (written as <stage tag>.<metric>);
# gmnf evaluate --json lists them all.
summary_metrics: [mean_angle_deg, d_mean_rel, d_max_rel, flipped_faces]
