#!/usr/bin/env bash
# Install this build into a temporary prefix, then build and run docs/examples/01 against it
# with find_package(mobimo): the installed package must be usable by another project.
set -euo pipefail
build_dir="$1"; source_dir="$2"
work="$(mktemp -d)"; trap 'rm -rf "$work"' EXIT
cmake --install "$build_dir" --prefix "$work/prefix" >/dev/null
cmake -S "$source_dir/docs/examples/01_forward_kinematics" -B "$work/example" -G Ninja \
  -DCMAKE_PREFIX_PATH="$work/prefix" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$work/example" >/dev/null
out="$("$work/example/forward_kinematics")"
echo "$out"
# the zero-pose gripper position from Aldebaran's V4.0 numbers (docs/robots.md)
echo "$out" | grep -Eq "r_gripper at q=0: +0.2187 +-0.113 +0.08787" || { echo "unexpected output"; exit 1; }
echo "1 passed, 0 failed"
