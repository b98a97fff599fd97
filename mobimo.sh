#!/usr/bin/env bash
# mobimo: the one entry point. setup | build | run ARGS | test | demo | bench | fuzz | format
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
cd "$here"
# MOBIMO_SANITIZE=1: AddressSanitizer + UndefinedBehaviorSanitizer, in a build folder of its own
sanitize="${MOBIMO_SANITIZE:-0}"
if [ "$sanitize" = 1 ]; then
  build_dir="${MOBIMO_BUILD_DIR:-$here/build-sanitize}"
else
  build_dir="${MOBIMO_BUILD_DIR:-$here/build}"
fi

# Debian packages the project needs (docs/architecture.md); checked with dpkg -s first.
packages=(build-essential cmake ninja-build pkg-config ccache python3-dev libeigen3-dev libfcl-dev
  libccd-dev libompl-dev libboost-dev libboost-serialization-dev libboost-filesystem-dev
  libboost-system-dev liborocos-kdl-dev libkdl-parser-dev liburdfdom-dev liburdfdom-headers-dev
  liboctomap-dev libnanoflann-dev libhdf5-dev nlohmann-json3-dev libpugixml-dev libcli11-dev
  libspdlog-dev libfmt-dev libtbb-dev libgtest-dev libgmock-dev libbenchmark-dev hdf5-tools
  libcpp-httplib-dev libsqlite3-dev curl libassimp-dev libyaml-cpp-dev libopenmpi-dev openmpi-bin
  libmujoco-dev libqhull-dev libedf-dev libbiosig-dev libtorch-dev clang-format chromium
  clang libclang-rt-14-dev python3-websockets pybind11-dev python3-numpy python3-pytest)

usage() {
  cat <<'TXT'
usage: ./mobimo.sh COMMAND [ARGS]
  setup        install the Debian packages mobimo needs (nothing when all are present)
  build        configure (CMake + Ninja, Release with assertions, ccache) and build; CLI at build/bin/mobimo
  run ARGS     run the CLI: ./mobimo.sh run model info models/nao.urdf
  test         setup + build + run every test (CTest); ARGS go to ctest (-L core, -R Name)
               MOBIMO_SANITIZE=1: the same with ASan + UBSan, in build-sanitize/, for the
               tests of MOBIMO_SANITIZE_MODULES (default core;collision;scene;imitation;
               assist;reach) and the CLI and model tests
  demo         setup + build + show both robot models and a kinematics benchmark
  bench        run the benchmarks (JSON on stdout)
  fuzz [SECONDS] [TARGET...]  build the libFuzzer targets (clang, build-fuzz/) and run each
               (default all) for SECONDS (default 60); exits non-zero when one crashed (inputs
               in build-fuzz/crashes/); MOBIMO_FUZZ_SEED=N fixes the mutation sequence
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
  if ! command -v npm >/dev/null 2>&1; then
    # Node.js may come from elsewhere than Debian (then npm is its own); only install when absent
    local sudo=""
    [ "$(id -u)" -eq 0 ] || sudo="sudo"
    echo "mobimo setup: installing nodejs npm" >&2
    $sudo apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends nodejs npm >&2
  fi
  if [ ! -f web/node_modules/.package-lock.json ] ||
    [ web/package-lock.json -nt web/node_modules/.package-lock.json ]; then
    echo "mobimo setup: npm ci in web/" >&2
    (cd web && npm ci --no-audit --no-fund --loglevel=error) >&2
  fi
}

# The modules whose tests run sanitized (docs/robustness.md says why these).
sanitize_modules() { echo "${MOBIMO_SANITIZE_MODULES:-core;collision;scene;imitation;assist;reach}"; }

build() {
  local werror="${MOBIMO_WERROR:-ON}"
  local extra=()
  if [ "$sanitize" = 1 ]; then
    # the sanitized build runs the parsers' and servers' modules (MOBIMO_SANITIZE_MODULES), the
    # CLI and model tests; the planners', learners' and simulators' tests run in the plain build
    extra=(-DMOBIMO_SANITIZE=ON -DMOBIMO_BUILD_BENCH=OFF "-DMOBIMO_TEST_MODULES=$(sanitize_modules)")
  fi
  if [ ! -f "$build_dir/build.ninja" ]; then
    cmake -S "$here" -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithAssert \
      -DMOBIMO_WERROR="$werror" -DPython3_EXECUTABLE=/usr/bin/python3 "${extra[@]}" >&2
  fi
  if [ "$sanitize" = 1 ]; then
    cmake --build "$build_dir" --target mobimo_library_tests >&2
  else
    cmake --build "$build_dir" >&2
  fi
}

# Sanitizer settings for every sanitized run: a UB report or a leak fails the program.
sanitizer_env() {
  export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1:detect_stack_use_after_return=0}"
  export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
  export LSAN_OPTIONS="${LSAN_OPTIONS:-suppressions=$here/fuzz/lsan.supp:print_suppressions=0}"
}

# The libFuzzer targets of fuzz/, in the order ./mobimo.sh fuzz runs them.
fuzz_targets=(urdf srdf mvnx bvh mocap_yaml mxtp scene pddl_domain pddl_problem reach_map world edf)
fuzz_dir="${MOBIMO_FUZZ_BUILD_DIR:-$here/build-fuzz}"

# fuzz_build [TARGET...]: configure build-fuzz/ with clang and build those targets (default all)
fuzz_build() {
  if [ ! -f "$fuzz_dir/build.ninja" ]; then
    CC=clang CXX=clang++ cmake -S "$here" -B "$fuzz_dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithAssert \
      -DMOBIMO_FUZZ=ON -DMOBIMO_BUILD_TESTS=OFF -DMOBIMO_BUILD_BENCH=OFF -DMOBIMO_WERROR=ON >&2
  fi
  if [ $# -eq 0 ]; then
    cmake --build "$fuzz_dir" --target fuzzers >&2
  else
    local t names=()
    for t in "$@"; do names+=("fuzz_$t"); done
    cmake --build "$fuzz_dir" --target "${names[@]}" >&2
  fi
}

# fuzz_seeds TARGET...: the seed folder of each target, from the repository's files (fuzz/corpus/,
# models/, scenes/, config/, worlds/) and the shared recordings when present; rebuilt every run
fuzz_seeds() {
  local shared="$here/../shared/data"
  local seeds="$fuzz_dir/seeds"
  local wanted=" $* "
  mkdir -p "$seeds"
  seed() {  # seed TARGET FILE...: copy the files that exist into the target's seed folder
    local target="$1"
    shift
    [[ "$wanted" == *" $target "* ]] || return 0
    rm -rf "${seeds:?}/$target"
    mkdir -p "$seeds/$target"
    local f
    for f in "$@"; do [ -f "$f" ] && cp "$f" "$seeds/$target/"; done
    return 0
  }
  seed urdf models/*.urdf fuzz/corpus/urdf/*
  seed srdf models/*.srdf
  seed mvnx fuzz/corpus/mvnx/* "$shared/mocap/Meri-020.mvnx"
  seed bvh fuzz/corpus/bvh/* "$shared/mocap/test_mocap.bvh"
  seed scene scenes/plan/*.yaml
  seed pddl_domain scenes/assist/domestic.pddl
  seed pddl_problem scenes/assist/domestic-s*.pddl
  seed reach_map fuzz/corpus/reach_map/*
  seed world worlds/*.yaml
  seed edf fuzz/corpus/edf/* "$shared"/eeg/*.edf "$shared"/eeg/*.bdf "$shared"/eeg/*.gdf
  seed mxtp fuzz/corpus/mxtp/* "$shared"/mxtp/*.bin
  if [ -d "$seeds/mxtp" ] && ls "$shared"/mxtp/mxtp*.bin >/dev/null 2>&1; then
    # a stream: scale, metadata, poses
    cat "$shared"/mxtp/mxtp13.bin "$shared"/mxtp/mxtp12.bin "$shared"/mxtp/mxtp02.bin \
      "$shared"/mxtp/mxtp01.bin >"$seeds/mxtp/stream.bin" 2>/dev/null || true
  fi
  seed mocap_yaml  # first byte: even = BVH mapping, odd = imitation config
  if [ -d "$seeds/mocap_yaml" ]; then
    local f
    for f in config/mocap/*.yaml; do
      { printf '\0'; cat "$f"; } >"$seeds/mocap_yaml/mapping-$(basename "$f")"
    done
    for f in config/robots/*.yaml; do
      { printf '\1'; cat "$f"; } >"$seeds/mocap_yaml/config-$(basename "$f")"
    done
  fi
}

# fuzz_run SECONDS TARGET: one target, niced; its corpus grows in build-fuzz/corpus/TARGET/, a
# crashing input is saved in build-fuzz/crashes/TARGET/, the log in build-fuzz/fuzz_TARGET.log
fuzz_run() {
  local seconds="$1" target="$2"
  mkdir -p "$fuzz_dir/corpus/$target" "$fuzz_dir/crashes/$target"
  echo "== fuzz_$target for ${seconds}s" >&2
  # libhdf5 itself mallocs what a corrupt file's metadata says (H5C_protect); without ASan
  # that malloc fails, HDF5 reports an error and the reader throws MapFileError: let it fail
  # under ASan too (mobimo's own huge allocations then throw bad_alloc, which still fails)
  local asan="$ASAN_OPTIONS"
  [ "$target" = reach_map ] && asan="$asan:allocator_may_return_null=1"
  local rc=0
  # MOBIMO_FUZZ_SEED fixes libFuzzer's mutation sequence (CI sets it, so that a run explores
  # the same inputs each time and a new failure is the code's, not the dice's)
  local seed_flag=()
  [ -n "${MOBIMO_FUZZ_SEED:-}" ] && seed_flag=(-seed="$MOBIMO_FUZZ_SEED")
  ASAN_OPTIONS="$asan" nice -n 10 "$fuzz_dir/fuzz/fuzz_$target" -max_total_time="$seconds" \
    "${seed_flag[@]}" -timeout=25 -rss_limit_mb=2048 -print_final_stats=1 \
    -artifact_prefix="$fuzz_dir/crashes/$target/" "$fuzz_dir/corpus/$target" \
    "$fuzz_dir/seeds/$target" >"$fuzz_dir/fuzz_$target.log" 2>&1 || rc=$?
  [ $rc -ne 0 ] && tail -40 "$fuzz_dir/fuzz_$target.log" >&2
  grep -E "^stat::number_of_executed_units|^Done [0-9]+ runs" "$fuzz_dir/fuzz_$target.log" >&2 || true
  return $rc
}

# ./mobimo.sh fuzz [SECONDS] [TARGET...]: each target (default all) for SECONDS (default 60)
fuzz() {
  local seconds="${1:-60}"
  shift || true
  local targets=("$@")
  [ ${#targets[@]} -eq 0 ] && targets=("${fuzz_targets[@]}")
  local t
  for t in "${targets[@]}"; do
    [[ " ${fuzz_targets[*]} " == *" $t "* ]] || {
      echo "mobimo.sh fuzz: unknown target '$t' (one of: ${fuzz_targets[*]})" >&2
      exit 2
    }
  done
  # MOBIMO_FUZZ_BUILD=0: run the targets as built (another build of build-fuzz/ may be running)
  [ "${MOBIMO_FUZZ_BUILD:-1}" = 0 ] || fuzz_build "${targets[@]}"
  fuzz_seeds "${targets[@]}"
  sanitizer_env
  local failed=()
  for t in "${targets[@]}"; do
    fuzz_run "$seconds" "$t" || failed+=("$t")
  done
  if [ ${#failed[@]} -gt 0 ]; then
    echo "mobimo fuzz: crashes in: ${failed[*]} (inputs in $fuzz_dir/crashes/)" >&2
    exit 1
  fi
  echo "mobimo fuzz: no crash in ${seconds}s per target (${targets[*]})" >&2
}

needs_build() {
  [ -x "$build_dir/bin/mobimo" ] || return 0
  return 1
}

# One compound command read whole before it runs, then exit: editing this file while a long run
# (fuzz, test) is in progress cannot make bash read the rest of the edited file.
{
cmd="${1:-help}"
shift || true
case "$cmd" in
  setup) setup; web_setup ;;
  build) setup; web_setup; build ;;
  run) needs_build && { setup; build; }; exec "$build_dir/bin/mobimo" "$@" ;;
  test)
    setup; web_setup; build
    if [ "$sanitize" = 1 ]; then
      # the GoogleTest tests of the sanitized modules ("models" is a label too); the tests that
      # start the CLI run in the plain build (the CLI is not built here)
      sanitizer_env
      modules="$(sanitize_modules)"
      ctest --test-dir "$build_dir" --output-on-failure -j "$(nproc)" -L "^(${modules//;/|})\$" \
        -E '^(imitation_cli|assist_test_ws_interop)$' "$@"
    else
      ctest --test-dir "$build_dir" --output-on-failure -j "$(nproc)" "$@"
    fi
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
  fuzz) setup; fuzz "$@" ;;
  format)
    find include src apps tests bench docs fuzz -name '*.hpp' -o -name '*.cpp' | xargs clang-format -i ;;
  help|-h|--help) usage ;;
  *) echo "mobimo.sh: unknown command '$cmd'" >&2; usage >&2; exit 2 ;;
esac
exit
}
