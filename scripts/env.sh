# Source me: `source scripts/env.sh` puts the Foresight pip environment on this shell —
# the venv with ROS 2 Jazzy, the colcon install, and loopback-only DDS.
# (Run scripts/setup first; scripts/demo and scripts/test do that for you.)

_foresight_root="$(cd "$(dirname "${BASH_SOURCE[0]:-$0}")/.." && pwd)"
if [ ! -f "$_foresight_root/install/local_setup.bash" ]; then
    echo "foresight: workspace not built; run $_foresight_root/scripts/setup" >&2
    return 1 2>/dev/null || exit 1
fi
# The sourced scripts are not `set -u` clean: lift nounset for them and put it back afterwards.
# (Not via "$(set +o)": a command substitution does not inherit errexit, so restoring its output
# switched `set -e` off in the caller, and scripts/test went on after a failing lint.)
case $- in *u*) _foresight_nounset=1 ;; *) _foresight_nounset=0 ;; esac
set +u
# shellcheck disable=SC1091
source "$_foresight_root/.venv/bin/activate"
export AMENT_PREFIX_PATH="$_foresight_root/.venv${AMENT_PREFIX_PATH:+:$AMENT_PREFIX_PATH}"
# shellcheck disable=SC1091
source "$_foresight_root/install/local_setup.bash"
if [ "$_foresight_nounset" = 1 ]; then set -u; fi
unset _foresight_nounset
# DDS stays on this machine: every socket bound to loopback by the shipped Fast DDS profile
# (a discovery range of LOCALHOST alone still binds 0.0.0.0, and the profile needs it unset).
# FORESIGHT_DDS=network instead: discovery over the subnet, for projection workers on other hosts,
# on every interface or with the profile FORESIGHT_DDS_PROFILE names (`python -m foresight_ros.dds`).
if [ "${FORESIGHT_DDS:-loopback}" = network ]; then
    if [ -n "${FORESIGHT_DDS_PROFILE:-}" ]; then
        export FASTRTPS_DEFAULT_PROFILES_FILE="$FORESIGHT_DDS_PROFILE"
    else
        unset FASTRTPS_DEFAULT_PROFILES_FILE
    fi
    export ROS_AUTOMATIC_DISCOVERY_RANGE="${ROS_AUTOMATIC_DISCOVERY_RANGE:-SUBNET}"
else
    unset ROS_AUTOMATIC_DISCOVERY_RANGE
    export FASTRTPS_DEFAULT_PROFILES_FILE="$_foresight_root/packages/foresight_ros/config/fastdds_loopback.xml"
fi
# Override ROS_DOMAIN_ID per run to isolate runs.
export ROS_DOMAIN_ID="${ROS_DOMAIN_ID:-42}"
export RMW_IMPLEMENTATION="${RMW_IMPLEMENTATION:-rmw_fastrtps_cpp}"
export FORESIGHT_ROOT="$_foresight_root"
unset _foresight_root
