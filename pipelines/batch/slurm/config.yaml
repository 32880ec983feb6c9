# Sample Snakemake profile for the batch workflow on Slurm (Snakemake 7):
#   snakemake -s pipelines/batch/Snakefile --profile pipelines/batch/slurm \
#       --default-resources slurm_partition=PARTITION --config scans=DIR out=DIR
# Copy it and adapt it to your cluster (partition, account, limits). Each key
# is a snakemake command-line option without its dashes. The per-input
# requests (threads -> --cpus-per-task, mem_mb -> --mem, runtime -> -t minutes)
# come from the Snakefile, computed from the input's size (pipelines/batch/config.yaml).
slurm: true
jobs: 50                      # Slurm jobs at a time
keep-going: true              # a job Slurm kills (time, memory) does not stop the others
restart-times: 1              # one retry; memory and time grow with the attempt
latency-wait: 60              # shared file systems may show an output late
printshellcmds: true
max-status-checks-per-second: 1   # sacct/scontrol at most once a second
default-resources:
  - slurm_partition=batch     # replace with your partition (or override on the command line)
  # - slurm_account=myproject # when your cluster requires an account
