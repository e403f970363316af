#!/usr/bin/env bash
# The launcher, walker_stack (walker_ros/cli/stack.py; `walker_stack --help`), from any shell:
# with the PyPI set-up of `make setup` it sources scripts/env.sh first; on a full ROS 2 install,
# source your workspace's install/setup.bash before this script.
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
if [[ -d "$ROOT/.venv" ]]; then source "$ROOT/scripts/env.sh" || exit 2; fi
exec python3 -m walker_ros.cli.stack "$@"
