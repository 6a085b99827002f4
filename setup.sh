# Source this file (bash or zsh) after `make build` to use the built workspace:
#   source setup.sh
# It activates .venv, overlays install/, keeps DDS discovery on loopback unless
# ROS_AUTOMATIC_DISCOVERY_RANGE is already set, and puts the stack's executables
# (wind_stack, wind_replay, wind_calibrate, wind_player, observer_node, fusion_node,
# wind_world_node, wind_observability, propeller_sim_node)
# on PATH, since there is no `ros2 run` here.
if [ -n "${BASH_SOURCE:-}" ]; then
  _windvec_root=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
  _windvec_shell=bash
elif [ -n "${ZSH_VERSION:-}" ]; then
  _windvec_root=$(cd "$(dirname "${(%):-%x}")" && pwd)
  _windvec_shell=zsh
else
  _windvec_root=$(pwd)
  _windvec_shell=sh
fi

if [ ! -f "$_windvec_root/.venv/bin/activate" ] || [ ! -d "$_windvec_root/install" ]; then
  echo "windvec: workspace not built; run 'make build' in $_windvec_root first" >&2
  return 1 2>/dev/null || exit 1
fi

. "$_windvec_root/.venv/bin/activate"
if [ "$(cat "$_windvec_root/.venv/.windvec-mode" 2>/dev/null)" = "wheels" ]; then
  # The wheels install an ament prefix into the virtual environment itself.
  case ":${AMENT_PREFIX_PATH:-}:" in
    *":$VIRTUAL_ENV:"*) ;;
    *) export AMENT_PREFIX_PATH="$VIRTUAL_ENV${AMENT_PREFIX_PATH:+:$AMENT_PREFIX_PATH}" ;;
  esac
fi
if [ "$_windvec_shell" = sh ]; then
  COLCON_CURRENT_PREFIX="$_windvec_root/install" . "$_windvec_root/install/local_setup.sh"
else
  . "$_windvec_root/install/local_setup.$_windvec_shell"
fi
export ROS_AUTOMATIC_DISCOVERY_RANGE="${ROS_AUTOMATIC_DISCOVERY_RANGE:-LOCALHOST}"
for _windvec_pkg in wind_vector_estimator propeller_sim; do
  _windvec_bin="$_windvec_root/install/$_windvec_pkg/lib/$_windvec_pkg"
  case ":$PATH:" in
    *":$_windvec_bin:"*) ;;
    *) [ -d "$_windvec_bin" ] && PATH="$_windvec_bin:$PATH" ;;
  esac
done
export PATH
export WINDVEC_ROOT="$_windvec_root"
unset _windvec_root _windvec_shell _windvec_pkg _windvec_bin
