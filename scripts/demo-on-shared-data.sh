# Sourced by the scripts that run clothsim-demo on ../shared/data (real-pairs.sh,
# sim-vertices.sh, builtins-on-real-bodies.sh): sets build (first argument, default build), data
# (CLOTHSIM_DATA_DIR, default ../shared/data), demo, demo_args (the words of CLOTHSIM_DEMO_ARGS, given
# to every run of the demo, e.g. "--skin-smoothing 16") and out (a temporary folder removed on exit).
build=${1:-build}
data=${CLOTHSIM_DATA_DIR:-$(dirname "$0")/../../shared/data}
demo=$build/examples/clothsim-demo
read -r -a demo_args <<< "${CLOTHSIM_DEMO_ARGS:-}"
[ -x "$demo" ] || { echo "no $demo: build first" >&2; exit 2; }
[ -d "$data" ] || { echo "no data folder $data (set CLOTHSIM_DATA_DIR)" >&2; exit 2; }
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
