#!/bin/sh
# `mpirun -n 2 mobimo reach build` must give the map of the single-process build: the same
# content checksum, the same `reach info` (build time aside) and the same file bytes except the
# 8 bytes of the build_seconds attribute (and the seal's hash over them); rank 0 alone prints
# one JSON object.
# Usage: test_mpi_build.sh MOBIMO SOURCE_DIR. Exit 77 (skipped) without a working mpirun.
set -eu
mobimo=$1
source_dir=$2
if ! command -v mpirun >/dev/null 2>&1; then
  echo "mpirun not found: skipped"
  exit 77
fi
if ! command -v python3 >/dev/null 2>&1; then
  echo "python3 (to read the JSON) not found: skipped"
  exit 77
fi
# OpenMPI refuses root unless told (containers); harmless otherwise
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
if ! mpirun -n 2 --oversubscribe true >/dev/null 2>&1; then
  echo "mpirun cannot start 2 processes here: skipped"
  exit 77
fi
work=$(mktemp -d /tmp/mobimo_reach_mpi_XXXXXX)
trap 'rm -rf "$work"' EXIT

compare() {  # name, build arguments...
  name=$1
  shift
  "$mobimo" reach build "$@" --out "$work/$name-1.h5" --json >"$work/$name-1.json"
  mpirun -n 2 --oversubscribe "$mobimo" reach build "$@" --out "$work/$name-2.h5" --json \
    >"$work/$name-2.json" 2>"$work/$name-2.err" || {
    cat "$work/$name-2.err"
    exit 1
  }
  "$mobimo" reach info "$work/$name-1.h5" --json >"$work/$name-1.info"
  "$mobimo" reach info "$work/$name-2.h5" --json >"$work/$name-2.info"
  python3 - "$work/$name" <<'EOF'
import json, sys
base = sys.argv[1]
one = json.load(open(base + "-1.json"))
two = json.load(open(base + "-2.json"))  # fails unless stdout is exactly one JSON object
assert one["ranks"] == 1 and two["ranks"] == 2, (one["ranks"], two["ranks"])
for key in ("configs_sampled", "configs_valid", "voxels", "entries", "checksum",
            "part_a_valid", "part_a_sampled"):
    assert one[key] == two[key], (key, one[key], two[key])
i1 = json.load(open(base + "-1.info"))
i2 = json.load(open(base + "-2.info"))
i1.pop("build_s"), i2.pop("build_s")
assert i1 == i2, (i1, i2)
assert i1["entries"] > 1000, i1["entries"]
print(base.rsplit("/", 1)[1], "identical:", i1["entries"], "entries, checksum", i1["checksum"])
EOF
  # the files differ at most in the 8 bytes of build_seconds (no timestamps in the file) and in
  # the seal's hash, which covers them: compare after the seal's 32 bytes (docs/reach.md)
  tail -c +33 "$work/$name-1.h5" >"$work/$name-1.body"
  tail -c +33 "$work/$name-2.h5" >"$work/$name-2.body"
  differing=$(cmp -l "$work/$name-1.body" "$work/$name-2.body" | awk 'NR == 1 {first = $1} {last = $1; n++} END {print n + 0, last - first}')
  set -- $differing
  if [ "$1" -gt 8 ] || [ "$2" -ge 8 ]; then
    echo "$name: files differ in $1 bytes over a span of $2 bytes (more than build_seconds)"
    exit 1
  fi
}

compare nao --robot "$source_dir/models/nao.urdf" --root r_sole --tip r_gripper \
  --mode double-support --step legs=0.4,arms=0.6 --voxel 0.02
compare omnirob --robot "$source_dir/models/omnirob.urdf" --root lwr_link_0 --tip tcp \
  --mode arm --step default=1.0 --voxel 0.05 --faithful
echo "mpirun -n 2 builds the single-process maps"
