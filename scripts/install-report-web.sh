#!/usr/bin/env bash
# Installs the pinned npm packages of the HTML report into engine/report/web/node_modules
# with `npm ci`: vega and vega-embed (their minified builds are inlined into every
# report at build time), vega-lite (the build compiles the report's charts with it), wabt
# (the build assembles the scatterplots' point painter, cloud.wat, with it) and
# playwright-core (the report tests drive Debian's chromium with it). Idempotent: does nothing when the installed tree matches
# package-lock.json (a stamp of its hash). The build fails, naming this script, when
# the libraries are missing.
set -euo pipefail
exec bash "$(dirname "$0")/npm-ci-if-changed.sh" engine/report/web install-report-web
