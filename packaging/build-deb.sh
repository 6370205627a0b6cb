#!/usr/bin/env bash
# Builds the rapportd Debian package (and the rapport source package) from
# the tree, in one command:
#
#   packaging/build-deb.sh [--version X] [--out DIR] [--ref REF]
#                          [--workdir DIR] [--binary-only] [--rebuild]
#
# debian/ lives under packaging/, so the tree is exported to a work
# directory, packaging/debian is put at its root, and dpkg-buildpackage runs
# there (source + binary, unsigned). Only what ships is built
# (RAPPORT_BUILD_TESTS=OFF, DEB_BUILD_OPTIONS="nocheck parallel=2").
#
#   --version X    package version (native: no '-'); default: the changelog's
#   --out DIR      where the .deb, .dsc, .tar.xz, .changes go (default build-deb/)
#   --ref REF      export `git archive REF` instead of the work tree
#                  (default: every tracked or untracked, non-ignored file of
#                  the work tree: what a clean checkout of it would hold)
#   --workdir DIR  export into DIR (default: a fresh temporary directory,
#                  removed at the end unless --workdir is given)
#   --binary-only  binary package only (-b), no source package
#   --rebuild      reuse the export and the compiled objects in --workdir as
#                  they are (the caller may have edited files there): only
#                  the version changes, the package step reruns (-b -nc)
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
repo=$(cd "$here/.." && pwd)
version="" out="$repo/build-deb" ref="" workdir="" binary_only=0 rebuild=0
while [ $# -gt 0 ]; do
  case "$1" in
    --version) version=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --ref) ref=$2; shift 2 ;;
    --workdir) workdir=$2; shift 2 ;;
    --binary-only) binary_only=1; shift ;;
    --rebuild) rebuild=1; binary_only=1; shift ;;
    -h|--help) sed -n '2,24p' "$0"; exit 0 ;;
    *) echo "build-deb: unknown argument '$1'" >&2; exit 64 ;;
  esac
done
case "$version" in
  *-*) echo "build-deb: '$version': the package is native, a version has no '-revision'" >&2; exit 64 ;;
esac

keep_workdir=1
if [ -z "$workdir" ]; then
  [ "$rebuild" = 1 ] && { echo "build-deb: --rebuild needs --workdir" >&2; exit 64; }
  workdir=$(mktemp -d /tmp/rapport-deb.XXXXXX)
  keep_workdir=0
fi
workdir=$(mkdir -p "$workdir" && cd "$workdir" && pwd)
src="$workdir/rapport"
cleanup() { [ "$keep_workdir" = 1 ] || rm -rf "$workdir"; }
trap cleanup EXIT

if [ "$rebuild" = 1 ]; then
  [ -d "$src/debian" ] || { echo "build-deb: --rebuild: no previous build in $src" >&2; exit 66; }
  # Forget what debhelper did last time, keep the CMake build directory
  # (obj-*): ninja then only relinks nothing and reinstalls.
  rm -rf "$src/debian/.debhelper" "$src/debian/rapportd" "$src/debian/tmp" \
         "$src/debian/files" "$src/debian/debhelper-build-stamp"
  rm -f "$src"/debian/*.debhelper.log "$src"/debian/*.substvars "$src"/debian/*.debhelper
  cp "$repo/packaging/debian/changelog" "$src/debian/changelog"
else
  rm -rf "$src" && mkdir -p "$src"
  if [ -n "$ref" ]; then
    git -C "$repo" archive --format=tar "$ref" | tar -x -C "$src"
  else
    (cd "$repo" && git ls-files -z --cached --others --exclude-standard \
       | xargs -0 -r sh -c 'for f; do [ -e "$f" ] && printf "%s\0" "$f"; done' sh \
       | tar --null -T - -cf -) | tar -x -C "$src"
  fi
  [ -f "$src/packaging/debian/control" ] || { echo "build-deb: no packaging/debian in the export" >&2; exit 66; }
  cp -a "$src/packaging/debian" "$src/debian"
fi

if [ -n "$version" ] && [ "$version" != "$(cd "$src" && dpkg-parsechangelog -S Version)" ]; then
  # A new top entry, so dpkg-buildpackage, the file names and dpkg all see X.
  rev=$(git -C "$repo" describe --always --dirty 2>/dev/null || echo unknown)
  maint=$(sed -n 's/^Maintainer: //p' "$src/debian/control")
  { printf 'rapport (%s) unstable; urgency=medium\n\n' "$version"
    printf '  * Build of %s as version %s.\n\n' "$rev" "$version"
    printf ' -- %s  %s\n\n' "$maint" "$(date -R)"
    cat "$src/debian/changelog"; } > "$src/debian/changelog.new"
  mv "$src/debian/changelog.new" "$src/debian/changelog"
fi
version=$(cd "$src" && dpkg-parsechangelog -S Version)

export DEB_BUILD_OPTIONS="nocheck parallel=2"
flags=(-us -uc)
if [ "$rebuild" = 1 ]; then flags+=(-b -nc)
elif [ "$binary_only" = 1 ]; then flags+=(-b)
fi
echo "build-deb: rapport $version in $src (dpkg-buildpackage ${flags[*]})" >&2
(cd "$src" && dpkg-buildpackage "${flags[@]}")

mkdir -p "$out"
arch=$(dpkg --print-architecture)
shopt -s nullglob
artifacts=("$workdir"/rapport*_"$version"_*.deb "$workdir"/rapport*_"$version"_*.changes
           "$workdir"/rapport*_"$version"_*.buildinfo "$workdir"/rapport_"$version".ds[c]
           "$workdir"/rapport_"$version".tar.*)
[ -f "$workdir/rapportd_${version}_${arch}.deb" ] || { echo "build-deb: no .deb produced" >&2; exit 1; }
cp "${artifacts[@]}" "$out/"
echo "build-deb: $out/rapportd_${version}_${arch}.deb" >&2
