#!/usr/bin/env bash
# Installs the HDL tools the RTL co-simulation needs (Debian packages): verilator (lint and
# co-simulation), iverilog (the second, independent simulator) and yosys (synthesis), and
# gtkwave with xvfb-run (the test that loads a saved waveform view in GTKWave on a virtual X
# display; its fst2vcd is the second FST reader of the trace tests). Run as root on
# Debian/Ubuntu. Does nothing when all are already on PATH.
set -euo pipefail
missing=()
for tool in verilator iverilog yosys gtkwave fst2vcd xvfb-run; do
  if ! command -v "$tool" >/dev/null 2>&1; then
    missing+=("$tool")
  fi
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-hdl-tools: verilator, iverilog, yosys, gtkwave and xvfb-run are installed"
  exit 0
fi
echo "install-hdl-tools: installing ${missing[*]}"
if [ "$(id -u)" -ne 0 ]; then
  if command -v sudo >/dev/null 2>&1; then
    SUDO=sudo
  else
    echo "error: installing ${missing[*]} needs root (apt-get); run this script as root" >&2
    exit 2
  fi
else
  SUDO=
fi
if ! command -v apt-get >/dev/null 2>&1; then
  echo "error: apt-get not found; install ${missing[*]} with your system's package manager" >&2
  exit 2
fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update
# The Debian package of Icarus Verilog is `iverilog`; verilator needs a C++ compiler and make
# to build its models; xvfb-run is in `xvfb` and needs `xauth`.
$SUDO apt-get install -y --no-install-recommends verilator iverilog yosys g++ make \
  gtkwave xvfb xauth
for tool in verilator iverilog yosys gtkwave fst2vcd xvfb-run; do
  command -v "$tool" >/dev/null 2>&1 || { echo "error: $tool still missing" >&2; exit 2; }
done
verilator --version
iverilog -V 2>/dev/null | head -1 || true
yosys -V
