#!/usr/bin/env bash
# The installed package: `cmake --install` of this build into a scratch prefix, then the
# consumer project (tests/consumer) configured against it with find_package(tvmmp), built and
# run; and the installed plan-grasp finds its shipped configs without the source tree.
#   consumer_test.sh BUILD_DIR SOURCE_DIR
set -u
build=$1
src=$2
source "$(dirname "$0")/cli_lib.sh"
cmake --install "$build" --prefix "$tmp/prefix" >"$tmp/install.log" 2>&1
check "cmake --install: headers, libraries, package, tools, data" bash -c "test $? -eq 0 && test -f '$tmp/prefix/include/tvmmp/planner/planner.h' && test -f '$tmp/prefix/lib/cmake/tvmmp/tvmmpConfig.cmake' && test -x '$tmp/prefix/bin/plan-grasp' && test -f '$tmp/prefix/share/tvmmp/configs/tasks/lift.yaml'"
cmake -S "$src/tests/consumer" -B "$tmp/consumer" -DCMAKE_PREFIX_PATH="$tmp/prefix" >"$tmp/configure.log" 2>&1 &&
  cmake --build "$tmp/consumer" >"$tmp/build.log" 2>&1
check "the consumer builds against the installed package" bash -c "test $? -eq 0 || { cat '$tmp/configure.log' '$tmp/build.log'; false; }"
"$tmp/consumer/lift_ball" >"$tmp/out" 2>&1
check "the consumer plans the ball's lift" bash -c "test $? -eq 0 && grep -q '^tvmmp [0-9][0-9.e+-]* min_tvmmp' '$tmp/out' || { cat '$tmp/out'; false; }"
# The installed tool, run from elsewhere, takes its data from <prefix>/share/tvmmp.
mkdir -p "$tmp/elsewhere"
(cd "$tmp/elsewhere" && env -u TVMMP_DATA_DIR "$tmp/prefix/bin/plan-grasp" --max-candidates 60 --refine-evaluations 2 >"$tmp/pg.json" 2>"$tmp/err")
check "the installed plan-grasp uses the installed configs" python3 -c "
import json; d = json.load(open('$tmp/pg.json'))
assert d['hand_file'].startswith('$tmp/prefix/share/tvmmp/'), d['hand_file']
"
# The installed Python package, from the prefix, with the installed configs.
if [ -d "$build/python/tvmmp" ]; then
  site=$(ls -d "$tmp"/prefix/lib/python3*/dist-packages 2>/dev/null | head -1)
  (cd "$tmp/elsewhere" && env -u TVMMP_DATA_DIR PYTHONPATH="$site" /usr/bin/python3 -c "
import tvmmp
assert tvmmp.__file__.startswith('$tmp/prefix/'), tvmmp.__file__
assert tvmmp.DATA_DIR == '$tmp/prefix/share/tvmmp', tvmmp.DATA_DIR
r = tvmmp.measure(tvmmp.load_instance(tvmmp.DATA_DIR + '/configs/instances/paper_case2_s.yaml'))
assert r['status'] == 'optimal', r
print('tvmmp', r['tvmmp'])
" >"$tmp/py.out" 2>&1)
  check "the installed Python package imports from the prefix and uses its configs" bash -c "test $? -eq 0 || { cat '$tmp/py.out'; false; }"
fi
exit $fail
