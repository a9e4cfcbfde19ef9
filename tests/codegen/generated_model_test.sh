#!/bin/sh
# terminus generate, tested against the engine: the diagram's generated model is built (with its
# own CMakeLists.txt, the flags the engine is built with), its driver run, and its CSV compared
# with `terminus run`'s byte for byte: the same doubles at every logged sample. Then an allocation
# probe (allocation_probe.cpp) steps the model 10^4 times after initialize and counts the heap
# allocations: none.
#   generated_model_test.sh TERMINUS SOURCE_DIR WORK DIAGRAM [OPTIONS...]
# OPTIONS go to both terminus generate (--solver, --step) and both runs (--stop, --log-step),
# each to the ones that take it.
set -eu
terminus=$1 source=$2 work=$3 diagram=$4
shift 4
generate_options="" run_options=""
while [ $# -gt 0 ]; do
  case $1 in
    --solver|--step) generate_options="$generate_options $1 $2" ;;
    --stop|--log-step) run_options="$run_options $1 $2" ;;
    *) echo "unknown option $1" >&2; exit 2 ;;
  esac
  shift 2
done
name=$(basename "$diagram" .tdl)
rm -rf "$work"
mkdir -p "$work"
"$terminus" generate "$diagram" --out "$work/model" --name "$name" $generate_options > /dev/null
# The probe's project builds the model's as a subproject.
cat > "$work/CMakeLists.txt" <<CMAKE
cmake_minimum_required(VERSION 3.16)
project(probe LANGUAGES CXX)
add_subdirectory(model)
add_executable(allocation_probe $source/tests/codegen/allocation_probe.cpp)
target_link_libraries(allocation_probe PRIVATE $name)
target_include_directories(allocation_probe PRIVATE $source)
target_compile_definitions(allocation_probe PRIVATE MODEL_HEADER="$name.hpp" MODEL=$name)
CMAKE
cmake -S "$work" -B "$work/build" -DCMAKE_BUILD_TYPE=Release > "$work/configure.log"
cmake --build "$work/build" -j2 > "$work/build.log" 2>&1 || { cat "$work/build.log"; exit 1; }
"$work/build/model/${name}_run" --out "$work/generated.csv" $run_options
"$terminus" run "$diagram" --quiet --out "$work/engine.csv" $generate_options $run_options
rows=$(wc -l < "$work/engine.csv")
if ! cmp "$work/generated.csv" "$work/engine.csv"; then
  echo "$name: the generated model's CSV differs from the engine's ($rows lines):" >&2
  diff "$work/generated.csv" "$work/engine.csv" | head -5 >&2
  exit 1
fi
[ "$rows" -gt 100 ] || { echo "$name: only $rows lines logged" >&2; exit 1; }
echo "$name$generate_options: the generated model's $rows lines are the engine's, byte for byte"
"$work/build/allocation_probe"
