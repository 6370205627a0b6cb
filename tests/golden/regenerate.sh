#!/usr/bin/env bash
# Rewrites tests/golden/scenarios/*.chk from the code as built, each from two
# runs that must agree, and shows what changed: review the diff like code.
# Usage: tests/golden/regenerate.sh [NAME...]   (default: every scenario)
# RAPPORT_BUILD_DIR picks the build tree (default build/release).
set -euo pipefail
cd "$(dirname "$0")/../.."
build=${RAPPORT_BUILD_DIR:-build/release}
cmake --build "$build" --target rapportd rapport-synth
python3 tests/golden/golden.py --rapportd "$build/bin/rapportd" --synth "$build/bin/rapport-synth" --regenerate "$@"
git --no-pager diff --stat -- tests/golden/scenarios/
