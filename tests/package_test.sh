#!/usr/bin/env bash
# Installs the built project into a temporary prefix, builds examples/package_consumer
# against it with find_package(terminus), and runs it.
set -euo pipefail
build=$1
source=$2
flags=${3:-}   # the build's sanitizer flags, which a program linking its libraries needs too
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cmake --install "$build" --prefix "$work/prefix" >/dev/null
cmake -S "$source/examples/package_consumer" -B "$work/consumer" -DCMAKE_PREFIX_PATH="$work/prefix" -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_CXX_FLAGS="$flags" -DCMAKE_EXE_LINKER_FLAGS="$flags" >/dev/null
cmake --build "$work/consumer" -j2 >/dev/null
"$work/consumer/consumer"
test -x "$work/prefix/bin/terminus"
"$work/prefix/bin/terminus" blocks terminal | grep -q "eq. (13)"
echo "package: installed, found by find_package, linked and run"
