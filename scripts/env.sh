# Source this file (bash, also under `set -u`): `source scripts/env.sh`.
# Afterwards every documented command works in this shell: the venv, the built interfaces
# (walker_msgs) and walker_ros, localhost-only DDS, and a ROS_DOMAIN_ID you may override first.

_walker_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
_walker_venv="${_walker_root}/.venv"
_walker_install="${_walker_root}/install"

if [[ ! -x "${_walker_venv}/bin/python" ]]; then
  echo "walker_ros: no .venv yet; run 'make setup' in ${_walker_root} first" >&2
  return 1 2>/dev/null || exit 1
fi

export VIRTUAL_ENV="${_walker_venv}"
# The executables live where `ros2 run` looks for them (lib/walker_ros); put them on PATH too.
export PATH="${_walker_venv}/bin:${_walker_install}/lib/walker_ros:${_walker_install}/bin:${PATH:-}"
_walker_py="$("${_walker_venv}/bin/python" -c 'import sys; print(f"python{sys.version_info[0]}.{sys.version_info[1]}")')"
export AMENT_PREFIX_PATH="${_walker_install}:${_walker_venv}${AMENT_PREFIX_PATH:+:${AMENT_PREFIX_PATH}}"
export CMAKE_PREFIX_PATH="${_walker_install}:${_walker_venv}${CMAKE_PREFIX_PATH:+:${CMAKE_PREFIX_PATH}}"
# walker_ros is installed in develop mode (colcon --symlink-install): its sources and the egg-info
# colcon keeps in build/walker_ros are what the installed executables import.
export PYTHONPATH="${_walker_root}:${_walker_root}/build/walker_ros:${_walker_install}/lib/${_walker_py}/site-packages${PYTHONPATH:+:${PYTHONPATH}}"
export LD_LIBRARY_PATH="${_walker_install}/lib:${_walker_venv}/lib${LD_LIBRARY_PATH:+:${LD_LIBRARY_PATH}}"

# DDS stays on this machine: the shipped Fast DDS profile binds every socket to 127.0.0.1 and
# confines discovery's multicast to the loopback interface. (Measured here: with
# ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST the Kilted rmw adds a socket on the machine's network
# address despite the profile; with SUBNET and the profile there is none. test_ros_foundation.py
# checks the sockets of a running node.)
export RMW_IMPLEMENTATION="${RMW_IMPLEMENTATION:-rmw_fastrtps_cpp}"
export ROS_AUTOMATIC_DISCOVERY_RANGE="${ROS_AUTOMATIC_DISCOVERY_RANGE:-SUBNET}"
export FASTDDS_DEFAULT_PROFILES_FILE="${FASTDDS_DEFAULT_PROFILES_FILE:-${_walker_root}/config/fastdds_localhost.xml}"
# A domain the user did not name is marked as this file's default: the launcher then walks in a
# free domain of its own (walker_stack), and keeps one the user exported.
if [[ -z "${ROS_DOMAIN_ID:-}" ]]; then
  export ROS_DOMAIN_ID=42 WALKER_ROS_DEFAULT_DOMAIN=42
fi
# Numbers bit for bit the same on every x86-64 CPU: OpenBLAS picks its kernels by CPU (AVX-512
# ones here), which moves linear solves in their last bit (1e-13 over a 200-step paper run,
# measured); one kernel family for all, AVX2/FMA, which every x86-64 CPU since 2013 has. The
# reference runs in test/data were taken with it; a value you export is kept.
if [[ "$(uname -m)" == "x86_64" ]]; then
  export OPENBLAS_CORETYPE="${OPENBLAS_CORETYPE:-Haswell}"
fi
export WALKER_ROS_ROOT="${_walker_root}"
unset _walker_root _walker_venv _walker_install _walker_py
