#!/usr/bin/env bash
# mobimo: the one entry point. setup | build | run ARGS | test | demo | bench | format
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
cd "$here"
build_dir="${MOBIMO_BUILD_DIR:-$here/build}"

# Debian packages the project needs (docs/architecture.md); checked with dpkg -s first.
packages=(build-essential cmake ninja-build pkg-config ccache python3-dev libeigen3-dev libfcl-dev
  libccd-dev libompl-dev libboost-dev libboost-serialization-dev libboost-filesystem-dev
  libboost-system-dev liborocos-kdl-dev libkdl-parser-dev liburdfdom-dev liburdfdom-headers-dev
  liboctomap-dev libnanoflann-dev libhdf5-dev nlohmann-json3-dev libpugixml-dev libcli11-dev
  libspdlog-dev libfmt-dev libtbb-dev libgtest-dev libgmock-dev libbenchmark-dev
  libcpp-httplib-dev libsqlite3-dev curl libassimp-dev libyaml-cpp-dev libopenmpi-dev openmpi-bin
  libmujoco-dev libqhull-dev libedf-dev libbiosig-dev libtorch-dev clang-format nodejs npm chromium)

usage() {
  cat <<'TXT'
usage: ./mobimo.sh COMMAND [ARGS]
  setup        install the Debian packages mobimo needs (nothing when all are present)
  build        configure (CMake + Ninja, Release with assertions, ccache) and build; CLI at build/bin/mobimo
  run ARGS     run the CLI: ./mobimo.sh run model info models/nao.urdf
  test         setup + build + run every test (CTest)
  demo         setup + build + show both robot models and a kinematics benchmark
  bench        run the benchmarks (JSON on stdout)
  format       apply clang-format to every C++ file
TXT
}

setup() {
  local missing=()
  for p in "${packages[@]}"; do
    dpkg -s "$p" >/dev/null 2>&1 || missing+=("$p")
  done
  [ ${#missing[@]} -eq 0 ] && return 0
  if ! command -v apt-get >/dev/null 2>&1; then
    echo "mobimo setup: this system has no apt-get; install these packages by hand: ${missing[*]}" >&2
    exit 2
  fi
  local sudo=""
  [ "$(id -u)" -eq 0 ] || sudo="sudo"
  echo "mobimo setup: installing ${#missing[@]} packages: ${missing[*]}" >&2
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >&2
}

# The browser front end's packages (web/package-lock.json, from the npm registry); no browser
# download: the tests drive Debian's chromium.
web_setup() {
  [ -f web/package-lock.json ] || return 0
  if [ ! -f web/node_modules/.package-lock.json ] ||
    [ web/package-lock.json -nt web/node_modules/.package-lock.json ]; then
    echo "mobimo setup: npm ci in web/" >&2
    (cd web && npm ci --no-audit --no-fund --loglevel=error) >&2
  fi
}

build() {
  local werror="${MOBIMO_WERROR:-ON}"
  if [ ! -f "$build_dir/build.ninja" ]; then
    cmake -S "$here" -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithAssert \
      -DMOBIMO_WERROR="$werror" -DPython3_EXECUTABLE=/usr/bin/python3 >&2
  fi
  cmake --build "$build_dir" >&2
}

needs_build() {
  [ -x "$build_dir/bin/mobimo" ] || return 0
  return 1
}

cmd="${1:-help}"
shift || true
case "$cmd" in
  setup) setup; web_setup ;;
  build) setup; web_setup; build ;;
  run) needs_build && { setup; build; }; exec "$build_dir/bin/mobimo" "$@" ;;
  test)
    setup; web_setup; build
    ctest --test-dir "$build_dir" --output-on-failure -j "$(nproc)" "$@"
    ;;
  demo)
    setup; web_setup; build
    m="$build_dir/bin/mobimo"
    echo "== mobimo model info models/nao.urdf"; "$m" model info models/nao.urdf
    echo "== mobimo model info models/omnirob.urdf"; "$m" model info models/omnirob.urdf
    echo "== mobimo bench kinematics --robot models/omnirob.urdf --json"
    "$m" bench kinematics --robot models/omnirob.urdf --json
    echo "== mobimo bench kinematics --robot models/nao.urdf --chain r_sole:r_gripper --json"
    "$m" bench kinematics --robot models/nao.urdf --chain r_sole:r_gripper --json
    echo "== mobimo plan --scene scenes/plan/liquid_transport.yaml --planner bi2rrtstar --time 2 --json"
    "$m" plan --scene scenes/plan/liquid_transport.yaml --planner bi2rrtstar --time 2 --seed 1 \
      --out "$build_dir/demo_path.json" --json
    echo "== mobimo pddl plan scenes/assist/domestic.pddl scenes/assist/domestic-s5.pddl"
    "$m" pddl plan scenes/assist/domestic.pddl scenes/assist/domestic-s5.pddl
    recording="$here/../shared/data/mocap/test_mocap.mvnx"
    if [ -f "$recording" ]; then
      echo "== mobimo imitate $recording --json (trajectory and report in build/)"
      "$m" imitate "$recording" --out "$build_dir/demo_traj.csv" \
        --report "$build_dir/demo_imitation.html" --json
    fi
    ;;
  bench)
    # Every capability's benchmark, each printing one JSON object on stdout (progress on stderr).
    # MOBIMO_BENCH_QUICK=1 skips the long ones (NAO map build, planner sweep).
    setup; build
    m="$build_dir/bin/mobimo"
    out="$build_dir/bench"
    mkdir -p "$out"
    quick="${MOBIMO_BENCH_QUICK:-0}"
    b() { echo "== mobimo $*" >&2; "$m" "$@"; }
    b bench kinematics --robot models/omnirob.urdf --json
    b bench kinematics --robot models/nao.urdf --chain r_sole:r_gripper --json
    if [ -d "$here/../shared/data/mocap" ]; then b bench imitation --json; fi
    b motor bench --json
    b assist bench --objects 50,200,1000,2000 --seed 1 --json
    b kb bench --writes 200 --json
    b reach build --robot models/omnirob.urdf --root lwr_link_0 --tip tcp --mode arm \
      --step default=0.5 --voxel 0.05 --out "$out/omnirob_rm.h5" --json
    b reach invert "$out/omnirob_rm.h5" --out "$out/omnirob_irm.h5" --json
    b reach eval "$out/omnirob_irm.h5" --grasps 200 --seed 1 --json
    # first solution: ours against RRTConnect with our edge check (the reference) and with OMPL's,
    # on the tuning scene (collision_free) and the reporting scene (chicane)
    for scene in collision_free chicane; do
      b bench plan --scene "scenes/plan/$scene.yaml" --runs 50 --time 0.5 --seed 1 \
        --planners bi2rrtstar,ompl:RRTConnect_culled,ompl:RRTConnect --json
    done
    if [ "$quick" != 1 ]; then
      b reach build --robot models/nao.urdf --root r_sole --tip r_gripper --mode double-support \
        --step legs=0.2,arms=0.3 --voxel 0.02 --out "$out/nao_rm.h5" --json
      b reach invert "$out/nao_rm.h5" --out "$out/nao_irm.h5" --json
      b reach eval "$out/nao_irm.h5" --grasps 200 --seed 1 --json
      for scene in collision_free liquid_transport cart_pulling; do
        planners=bi2rrtstar,bi2rrtstar_faithful,ompl:RRTConnect_culled,ompl:RRTConnect,ompl:RRTstar
        [ "$scene" = collision_free ] && planners=$planners,ompl:InformedRRTstar,ompl:BITstar
        [ "$scene" != collision_free ] && planners=$planners,ompl:RRTConnect_plain
        b bench plan --scene "scenes/plan/$scene.yaml" --planners "$planners" --runs 10 --time 10 \
          --out "$out/plan_$scene.log" --report "$out/plan_$scene.html" --json
      done
    fi
    ;;
  format)
    find include src apps tests bench docs -name '*.hpp' -o -name '*.cpp' | xargs clang-format -i ;;
  help|-h|--help) usage ;;
  *) echo "mobimo.sh: unknown command '$cmd'" >&2; usage >&2; exit 2 ;;
esac
