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
# The installed library of subsystems, found by `use` from a diagram outside the repository,
# beside the installed program's bin/ (the prefix is not the one configured).
mkdir -p "$work/elsewhere"
cat > "$work/elsewhere/inverse.tdl" <<'TDL'
use "znn.tdl"
param gain = 10
M = [2 + sin(t), cos(t); -cos(t), 2 + sin(t)]
X, E, J = znn_linear(M, eye(2), gain = gain, initial = zeros(2, 2))
log J
simulate stop = 1, solver = ode4, step = 1e-3
TDL
(cd "$work/elsewhere" && env -u TERMINUS_PATH "$work/prefix/bin/terminus" run inverse.tdl --quiet)
test -f "$work/prefix/share/terminus/lib/znn.tdl"
# The Python package, where the build made one: imported from the prefix's site-packages,
# outside the build tree, its library of subsystems found as the installed program finds it.
python=${4:-}
if [ -n "$python" ]; then
  site=$(ls -d "$work"/prefix/lib/python3*/dist-packages)
  (cd "$work/elsewhere" && env -u TERMINUS_PATH PYTHONPATH="$site" "$python" -c '
import terminus
r = terminus.load("inverse.tdl").run(stop=0.1)
assert r["J"].shape == (len(r.t), 1, 1) and r.summary["status"] == "completed"
print("python: imported from the install, ran inverse.tdl")')
fi
echo "package: installed, found by find_package, linked and run; its library found by use"
