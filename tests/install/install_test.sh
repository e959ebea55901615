#!/usr/bin/env bash
# Installs a stem build tree into a temporary prefix and uses it as someone else would:
#  1. mode `install`: `cmake --install` into PREFIX; mode `deb`: CPack makes the .deb (its
#     metadata and file list are checked) and it is unpacked with dpkg-deb -x, PREFIX being the
#     unpacked tree's install prefix. The CMake package and the pkg-config file hold no path of
#     the source or build tree;
#  2. a ten-line consumer project (tests/install/consumer) finds it with find_package(stem),
#     builds, and runs: with STEM_DATA_DIR, and without it (a clear error naming STEM_DATA_DIR,
#     since the compiled install prefix is not PREFIX);
#  3. the installed `stem` command finds the installed data files (config/, scenes/) by itself;
#  4. the same consumer built with pkg-config only.
# Everything happens in a new temporary directory outside the source and build trees (removed on
# success, kept for inspection on failure).
# Usage: install_test.sh install|deb <cmake> <build dir> <source dir> <generator>
set -euo pipefail
mode=$1 cmake_exe=$2 build=$3 source=$4 generator=$5
unset STEM_DATA_DIR STEM_CONFIG_DIR
work=$(mktemp -d "${TMPDIR:-/tmp}/stem-install-test.XXXXXX")
echo "work directory: $work"

if [ "$mode" = install ]; then
  prefix=$work/prefix
  "$cmake_exe" --install "$build" --prefix "$prefix" > "$work/install.log"
else
  cpack_exe=$(dirname "$cmake_exe")/cpack
  "$cpack_exe" -G DEB --config "$build/CPackConfig.cmake" -B "$work/cpack" > "$work/cpack.log"
  deb=$(ls "$work"/cpack/stem_*.deb)
  echo "package: $(basename "$deb"), $(du -h "$deb" | cut -f1)"
  dpkg-deb -f "$deb" Package Version Architecture Depends
  # Outputs are captured before grep (grep -q would cut the pipe: SIGPIPE under pipefail).
  depends=$(dpkg-deb -f "$deb" Depends)
  [[ "$depends" == *libsdformat-dev* ]] || { echo "FAIL: Depends"; exit 1; }
  [[ "$depends" == *libc6* ]] || { echo "FAIL: no shlibdeps in Depends"; exit 1; }
  install_prefix=$(sed -n 's/^set(CPACK_PACKAGING_INSTALL_PREFIX "\(.*\)")$/\1/p' \
                   "$build/CPackConfig.cmake")
  dpkg-deb -c "$deb" > "$work/contents.txt"
  grep -q "\.$install_prefix/bin/stem$" "$work/contents.txt" || { echo "FAIL: file list"; exit 1; }
  dpkg-deb -x "$deb" "$work/root"
  prefix=$work/root$install_prefix
fi
for f in bin/stem lib/libstem_planner.a lib/libstem_sim.a include/stem/planner/search_planner.h \
         include/stem/core/paths.h lib/cmake/stem/stemConfig.cmake lib/cmake/stem/stemTargets.cmake \
         lib/pkgconfig/stem.pc share/stem/config/stem.yaml share/stem/scenes/earthquake.yaml; do
  [ -e "$prefix/$f" ] || { echo "FAIL: $f not installed"; exit 1; }
done
if grep -rlF -e "$source" -e "$build" "$prefix/lib/cmake/stem" "$prefix/lib/pkgconfig"; then
  echo "FAIL: the installed package names the source or build tree"; exit 1
fi
echo "installed into $prefix"

# 2. find_package(stem).
"$cmake_exe" -S "$source/tests/install/consumer" -B "$work/consumer" -G "$generator" \
  -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH="$prefix" > "$work/consumer-configure.log"
"$cmake_exe" --build "$work/consumer" > "$work/consumer-build.log"
cd "$work"
out=$(STEM_DATA_DIR="$prefix/share/stem" "$work/consumer/consumer")
echo "$out"
[[ "$out" == "consumer: scene earthquake, "*" objects, target human, method stem" ]] \
  || { echo "FAIL: unexpected consumer output"; exit 1; }
if err=$("$work/consumer/consumer" 2>&1); then
  echo "FAIL: the consumer found data files without STEM_DATA_DIR: $err"; exit 1
fi
echo "$err"
[[ "$err" == *"set STEM_DATA_DIR"* ]] || { echo "FAIL: unclear error"; exit 1; }

# 3. The installed command reads the installed data files.
version=$("$prefix/bin/stem" --version)
echo "$version"
[[ "$version" == *"data directory: $prefix/share/stem"* ]] \
  || { echo "FAIL: the installed stem does not use $prefix/share/stem"; exit 1; }
info=$("$prefix/bin/stem" scene info earthquake)
[[ "$info" == *"valid for an episode: yes"* ]] \
  || { echo "FAIL: installed stem scene info earthquake"; exit 1; }

# 4. pkg-config.
flags=$(PKG_CONFIG_PATH="$prefix/lib/pkgconfig" pkg-config --cflags --libs stem)
c++ -O1 "$source/tests/install/consumer/main.cpp" $flags -std=c++20 -o "$work/consumer_pc"
out=$(STEM_DATA_DIR="$prefix/share/stem" "$work/consumer_pc")
echo "pkg-config build: $out"
[[ "$out" == "consumer: scene earthquake, "* ]] || { echo "FAIL: pkg-config consumer"; exit 1; }
rm -rf "$work"
echo "PASS"
