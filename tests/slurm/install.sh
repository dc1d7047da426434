#!/usr/bin/env bash
# Install a single-node Slurm (Debian 12 / bookworm: Slurm 22.05) for the
# campaign array-job test. Idempotent: does nothing if the binaries exist.
# Needs root (or sudo). The Debian postinst scripts do not need systemd.
set -euo pipefail
if command -v sbatch >/dev/null && command -v slurmctld >/dev/null \
   && command -v slurmd >/dev/null && command -v munged >/dev/null; then
  echo "slurm already installed: $(dpkg-query -W -f '${Version}' slurmctld 2>/dev/null || echo '?')"
  exit 0
fi
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends \
  slurmctld slurmd slurm-client munge
echo "slurm installed: $(dpkg-query -W -f '${Version}' slurmctld)"
