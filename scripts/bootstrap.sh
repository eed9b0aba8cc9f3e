#!/usr/bin/env bash
# Installs every build and test dependency of ironflight from Debian packages.
# Idempotent and non-interactive: safe to run on every build.
set -euo pipefail

PACKAGES=(
  build-essential cmake pkg-config
  libfastrtps-dev libfastcdr-dev fastddsgen   # DDS middleware (ROS 2 rmw_fastrtps wire)
  libeigen3-dev                               # linear algebra for estimation/control
  liburdfdom-dev                              # URDF parsing
  libsimbody-dev                              # multibody plant
  libsuitesparse-dev                          # sparse LDL^T for the QP solver
  libgtest-dev libgmock-dev                   # tests
  libyaml-cpp-dev                             # launch configs (line-accurate errors)
  libcli11-dev                                # the ironflight CLI's arguments, help and usage errors (CLI11)
  libsqlite3-dev                              # rosbag2 sqlite3 recordings
  libssl-dev openssl libtinyxml2-dev          # DDS-Security keystores (libs/security; tests run openssl)
  cyclonedds-dev cyclonedds-tools             # foreign DDS vendor for interop tests
  iproute2                                    # network namespaces for distribution tests
  gnuplot-nox                                 # flight and campaign report plots
  libcli11-dev                                # CLI11 option parsing of the ironflight CLI (header-only)
  graphviz                                    # docs/architecture.svg (scripts/render_docs.sh)
  stress-ng                                   # CPU load for the under-load mission test
  slurm-wlm munge                             # campaigns on Slurm (scripts/slurm_local.sh, test_campaign_slurm)
  clang-format clang-tidy                     # the one C++ style (scripts/style.sh)
  python3                                     # idl/cmake/msg_to_idl.py: ironflight_msgs .msg/.srv -> .idl (stdlib only)
)

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "bootstrap: all ${#PACKAGES[@]} packages present"
  exit 0
fi

SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
echo "bootstrap: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
echo "bootstrap: done"
