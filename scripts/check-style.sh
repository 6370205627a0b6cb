#!/usr/bin/env bash
# Coding style (DEVELOPERS.md, "Coding style"): clang-format on every C++ file
# of the tree, then clang-tidy on the C++ files changed since STYLE_BASE.
# Usage: scripts/check-style.sh [build-dir]
#   build-dir: a configured build holding compile_commands.json (default
#              build/release, the one CI builds first; configuring is enough).
# Environment:
#   STYLE_BASE  git revision the change is measured from; the files changed
#               between its merge base with HEAD and the working tree are
#               tidied (default: the commit in .ci/style-base, else HEAD~5;
#               on a branch, STYLE_BASE=origin/main takes the branch).
#   STYLE_TIDY  changed (default) | all (every source of the build) | off
# Exit status: 0 clean, 1 a file is not formatted or clang-tidy reported an
# error, 2 a tool or the compile database is missing.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build/release}
tidy_mode=${STYLE_TIDY:-changed}
# .ci/style-base names the last commit whose whole tree was formatted and
# tidied; a session that re-checks the tree moves it.
default_base=HEAD~5
[ -f .ci/style-base ] && default_base=$(tr -d '[:space:]' < .ci/style-base)
base=${STYLE_BASE:-$default_base}
jobs=$(nproc)
fmt=clang-format-14
tidy=clang-tidy-14
start=$(date +%s)
for tool in "$fmt" "$tidy"; do
  command -v "$tool" >/dev/null || { echo "check-style: $tool not found (run scripts/install-deps.sh)" >&2; exit 2; }
done
failed=0

# 1. Formatting, every C++ file we keep in git (generated sources are not).
# One clang-format per batch of files; the files named in its diagnostics fail.
mapfile -t unformatted < <(git ls-files -z -- '*.cpp' '*.hpp' '*.h' '*.cpp.in' |
  { xargs -0 -r -n 60 "$fmt" --dry-run -Werror --ferror-limit=1 2>&1 || true; } |
  sed -n 's/^\(.*\):[0-9]*:[0-9]*: error: .*/\1/p' | sort -u)
if [ ${#unformatted[@]} -gt 0 ]; then
  failed=1
  echo "check-style: ${#unformatted[@]} file(s) not formatted by .clang-format:"
  printf '  %s\n' "${unformatted[@]:0:20}"
  [ ${#unformatted[@]} -le 20 ] || echo "  ... and $(( ${#unformatted[@]} - 20 )) more"
  for f in "${unformatted[@]:0:3}"; do
    echo "--- $f: what $fmt would change (first 40 lines)"
    "$fmt" "$f" | diff -u "$f" - | sed -n '3,42p' || true
  done
  echo "check-style: fix with: $fmt -i FILE..., or for the tree:"
  echo "  git ls-files -z '*.cpp' '*.hpp' '*.h' '*.cpp.in' | xargs -0 $fmt -i"
else
  echo "check-style: formatting ok"
fi

# 2. clang-tidy (.clang-tidy) on the changed sources, and for a changed header
# the translation unit that includes it (its own .cpp if it has one).
if [ "$tidy_mode" != off ]; then
  db="$build/compile_commands.json"
  [ -f "$db" ] || { echo "check-style: $db not found; configure a build first (scripts/build.sh release)" >&2; exit 2; }
  changed=()
  if [ "$tidy_mode" = changed ]; then
    if ! git rev-parse -q --verify "$base^{commit}" >/dev/null; then
      # Fewer commits than the default reaches back: take the whole history.
      [ -n "${STYLE_BASE:-}" ] && { echo "check-style: STYLE_BASE=$base is not a commit" >&2; exit 2; }
      base=$(git hash-object -t tree /dev/null)
    else
      base=$(git merge-base "$base" HEAD)
    fi
    mapfile -t changed < <(git diff --name-only --diff-filter=ACMR "$base" -- '*.cpp' '*.hpp' '*.h')
  fi
  # Prints "tu<TAB>why" lines, and "#header-filter<TAB>regex" first.
  mapfile -t plan < <(python3 - "$db" "$PWD" "$tidy_mode" "${changed[@]}" <<'EOF'
import json, os, re, subprocess, sys
# Translation units clang cannot parse: GCC-only vector builtins (__builtin_shuffle).
GCC_ONLY = {"perception/faces/src/cascade_eval.cpp"}
db, root, mode, changed = sys.argv[1], os.path.realpath(sys.argv[2]), sys.argv[3], sys.argv[4:]
tus = {os.path.realpath(e["file"]) for e in json.load(open(db))}
ours = sorted(t for t in tus if t.startswith(root + "/") and not t.startswith(root + "/build")
              and os.path.relpath(t, root) not in GCC_ONLY)
if mode == "all":
    print("#header-filter\t^" + re.escape(root) + "/(daemon|drivers|hal|perception|realtime|tests|tools)/")
    for t in ours: print(t + "\tall")
    sys.exit(0)
headers = [c for c in changed if not c.endswith(".cpp")]
print("#header-filter\t" + ("^(" + "|".join(re.escape(os.path.join(root, h)) for h in headers) + ")$" if headers else "^$"))
sources = {}
for f in subprocess.run(["git", "ls-files", "*.cpp", "*.hpp", "*.h"], capture_output=True, text=True, cwd=root).stdout.split():
    try: sources[os.path.join(root, f)] = open(os.path.join(root, f), errors="replace").read()
    except OSError: pass
out = {}
for c in changed:
    p = os.path.join(root, c)
    if c in GCC_ONLY:
        print("#skip\t" + c + " (GCC-only code, clang cannot parse it)")
        continue
    if c.endswith(".cpp"):
        out.setdefault(p, "changed") if p in tus else print("#skip\t" + c + " (not in the compile database)")
        continue
    sib = os.path.splitext(p)[0] + ".cpp"
    name = os.path.basename(c)
    pick = sib if sib in ours else None
    # Else the first translation unit that includes it, directly or through
    # other headers of ours (breadth first).
    todo, seen = [name], {name}
    while pick is None and todo:
        pat = re.compile(r'#include\s+"([^"]*/)?' + re.escape(todo.pop(0)) + '"')
        for f in sources:
            if not pat.search(sources[f]): continue
            if f in ours: pick = f; break
            if os.path.basename(f) not in seen: seen.add(os.path.basename(f)); todo.append(os.path.basename(f))
    if pick: out.setdefault(pick, "includes " + c)
    else: print("#skip\t" + c + " (no translation unit includes it)")
for t, why in out.items(): print(t + "\t" + why)
EOF
  )
  [ ${#plan[@]} -gt 0 ] || { echo "check-style: cannot read $db" >&2; exit 2; }
  header_filter=${plan[0]#*$'\t'}
  tus=()
  for line in "${plan[@]:1}"; do
    case "$line" in
      "#skip"*) echo "check-style: clang-tidy skips ${line#*$'\t'}" ;;
      *) tus+=("${line%%$'\t'*}") ;;
    esac
  done
  if [ ${#tus[@]} -eq 0 ]; then
    echo "check-style: clang-tidy: nothing to check (no C++ source changed since $(git rev-parse --short "$base" 2>/dev/null || echo "$base"), or none it can parse)"
  else
    echo "check-style: clang-tidy on ${#tus[@]} translation unit(s) (base $(git rev-parse --short "$base"))"
    logs=$(mktemp -d)
    trap 'rm -rf "$logs"' EXIT
    # GCC-only options in the database (-Wno-maybe-uninitialized) are not
    # clang's; -Wno-unknown-warning-option keeps them quiet.
    printf '%s\0' "${tus[@]}" | xargs -0 -r -n 1 -P "$jobs" sh -c '
      log="$1/$(echo "$5" | tr / _).log"
      "$0" -p "$2" --quiet --header-filter="$3" --extra-arg=-Wno-unknown-warning-option "$5" >"$log" 2>&1 ||
        echo "$5" >>"$1/failed"
    ' "$tidy" "$logs" "$build" "$header_filter" _
    for log in "$logs"/*.log; do
      # Drop clang's "N warnings generated." lines; keep the diagnostics.
      if grep -qE '(warning|error):' "$log"; then grep -vE '^[0-9]+ (warning|error)s? generated\.$' "$log"; fi
    done
    if [ -s "$logs/failed" ]; then
      failed=1
      echo "check-style: clang-tidy errors in:"
      sed 's/^/  /' "$logs/failed"
    else
      echo "check-style: clang-tidy ok (warnings above, if any, are advisory)"
    fi
  fi
fi
echo "check-style: $([ $failed -eq 0 ] && echo passed || echo FAILED) in $(( $(date +%s) - start )) s"
exit $failed
