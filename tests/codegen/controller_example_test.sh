#!/bin/sh
# README's example of generated code: examples/generated_controller, built against the PUMA560
# planner as terminus generate writes it, runs the planner for one period and checks that the
# tool tracked the path and the joints came back.
#   controller_example_test.sh TERMINUS SOURCE_DIR WORK
set -eu
terminus=$1 source=$2 work=$3
rm -rf "$work"
"$terminus" generate "$source/diagrams/puma560_rmp.tdl" --out "$work/model" --name puma560 > /dev/null
cmake -S "$source/examples/generated_controller" -B "$work/build" -DCMAKE_BUILD_TYPE=Release -DMODEL_DIR="$work/model" > "$work/configure.log"
cmake --build "$work/build" -j2 > "$work/build.log" 2>&1 || { cat "$work/build.log"; exit 1; }
"$work/build/controller"
