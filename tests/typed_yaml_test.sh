#!/usr/bin/env bash
# Every YAML value the project reads goes through the typed readers of
# metric/include/tvmmp/yaml_fields.h (they name the file, the key path and the expected type,
# and Parse() refuses non-UTF-8 bytes, tabs and repeated keys): no raw yaml-cpp conversion
# (`.as<T>()`) and no YAML::Load/LoadFile anywhere else in the sources.
#   typed_yaml_test.sh SOURCE_DIR
src=$1
hits=$(grep -rnE '\.as<|YAML::Load(File)?\(' --include='*.cpp' --include='*.h' \
         "$src/apps" "$src/planner" "$src/geometry" "$src/metric" | grep -v 'metric/include/tvmmp/yaml_fields.h:')
if [ -n "$hits" ]; then
  echo "FAIL raw yaml-cpp access outside yaml_fields.h (use yaml::Number, Integer, Bool, String, Key, Vector, LoadFile):"
  echo "$hits"
  exit 1
fi
echo "ok   every YAML read goes through yaml_fields.h"
