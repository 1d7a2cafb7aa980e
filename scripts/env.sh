# Source this file (bash) to use the hubo_ws workspace:  source scripts/env.sh
# Activates the ROS 2 underlay (apt Jazzy in /opt/ros/jazzy, else the PyPI wheels in .venv),
# keeps DDS on loopback (the suite's profile) and sources the workspace overlay when it is built.
_hubo_ws="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
_hubo_nounset=0; case $- in *u*) _hubo_nounset=1; set +u;; esac

if [ -f /opt/ros/jazzy/setup.bash ] && [ -z "${HUBO_USE_PYPI_ROS:-}" ]; then
  source /opt/ros/jazzy/setup.bash
fi
if [ -f "$_hubo_ws/.venv/bin/activate" ]; then
  source "$_hubo_ws/.venv/bin/activate"
  if [ ! -f /opt/ros/jazzy/setup.bash ] || [ -n "${HUBO_USE_PYPI_ROS:-}" ]; then
    # The venv is the ROS underlay: ament index and CMake packages live under $VIRTUAL_ENV.
    case ":${AMENT_PREFIX_PATH:-}:" in *":$VIRTUAL_ENV:"*) ;; *)
      export AMENT_PREFIX_PATH="$VIRTUAL_ENV${AMENT_PREFIX_PATH:+:$AMENT_PREFIX_PATH}";; esac
    case ":${CMAKE_PREFIX_PATH:-}:" in *":$VIRTUAL_ENV:"*) ;; *)
      export CMAKE_PREFIX_PATH="$VIRTUAL_ENV${CMAKE_PREFIX_PATH:+:$CMAKE_PREFIX_PATH}";; esac
  fi
fi
export ROS_DOMAIN_ID="${ROS_DOMAIN_ID:-37}"
export RMW_IMPLEMENTATION="${RMW_IMPLEMENTATION:-rmw_fastrtps_cpp}"
# Network rule: DDS stays on loopback. The suite's Fast DDS profile (one UDPv4 transport on
# 127.0.0.1, unicast discovery, no shared memory; src/hubo_common/hubo_common/dds.py
# says why), or the stock ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST with HUBO_DDS=localhost.
eval "$(python3 "$_hubo_ws/src/hubo_common/hubo_common/dds.py")" || {
  echo "env.sh: could not set the DDS environment; using LOCALHOST discovery" >&2
  export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST; unset FASTRTPS_DEFAULT_PROFILES_FILE; }
export PYTHONUNBUFFERED=1
if [ -z "${HUBO_ENV_NO_INSTALL:-}" ] && [ -f "$_hubo_ws/install/setup.bash" ]; then
  source "$_hubo_ws/install/setup.bash"
  # Console scripts (kinematics_node, hubo, hubo-bringup, ...) live in install/<pkg>/lib/<pkg>
  # (where `ros2 run` looks); put them on PATH since ros2cli is not available everywhere.
  for _hubo_bin in "$_hubo_ws"/install/*/lib/hubo_*; do
    case ":$PATH:" in *":$_hubo_bin:"*) ;; *) [ -d "$_hubo_bin" ] && PATH="$_hubo_bin:$PATH";; esac
  done
  export PATH
  unset _hubo_bin
fi
[ "$_hubo_nounset" = 1 ] && set -u
unset _hubo_ws _hubo_nounset
