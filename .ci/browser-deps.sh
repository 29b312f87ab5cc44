#!/usr/bin/env bash
# Debian's headless browser for the tests that open pages (tests/test_html.py: the HTML scene
# from file://; the web front end's tests): chromium and its selenium driver, about 500 MB
# (Playwright's own browser download does not work here), and the font the pages name.
# WebGL runs in it through SwiftShader (--enable-unsafe-swiftshader). Installs only what is
# missing, so a prepared machine pays nothing.
set -euo pipefail
PKGS="chromium chromium-driver fonts-dejavu-core"
missing=""
for p in $PKGS; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing="$missing $p"
done
if [ -z "$missing" ]; then
  exit 0
fi
echo "installing Debian packages:$missing"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
# shellcheck disable=SC2086
$SUDO apt-get install -y -qq --no-install-recommends $missing >/dev/null
