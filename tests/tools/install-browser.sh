#!/usr/bin/env bash
# Debian's chromium for the report's browser test (tests/test_workflow.py). Installs only what is
# missing, only as root with apt; otherwise says why and the test skips with that message.
set -uo pipefail
command -v chromium >/dev/null && exit 0
if [ "$(id -u)" != 0 ] || ! command -v apt-get >/dev/null; then
  echo "test tools: no chromium and no root apt-get: the browser test will skip" >&2; exit 0
fi
echo "test tools: installing Debian's chromium (browser test of the report)" >&2
{ apt-get update -q && DEBIAN_FRONTEND=noninteractive apt-get install -y -q chromium; } \
  > /tmp/fracmesh-install-browser.log 2>&1 || { echo "test tools: apt-get failed, see /tmp/fracmesh-install-browser.log" >&2; exit 0; }
