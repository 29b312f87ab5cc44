#!/usr/bin/env bash
# Debian packages kviewer needs on a fresh machine. Installs only what is missing, so a
# prepared machine pays nothing.
#   bash .ci/system-deps.sh          the desktop app and its tests: Xvfb, Mesa's GL and EGL
#                                    for VTK, the xcb libraries of Qt's xcb platform plugin
#   bash .ci/system-deps.sh browser  Debian's headless chromium and its selenium driver
#                                    (about 500 MB; Playwright's own browser download does
#                                    not work here) for the tests that open pages: the HTML
#                                    scene from file:// and `kviewer web`. WebGL runs in it
#                                    through SwiftShader (--enable-unsafe-swiftshader).
set -euo pipefail
if [ "${1:-}" = "browser" ]; then
  PKGS="chromium chromium-driver fonts-dejavu-core"
else
  PKGS="xvfb xauth libgl1 libegl1 libglx-mesa0 libgl1-mesa-dri libopengl0 \
libx11-6 libx11-xcb1 libxext6 libxrender1 libxi6 libxt6 libxcursor1 libxrandr2 libsm6 libice6 \
libxkbcommon0 libxkbcommon-x11-0 libxcb1 libxcb-cursor0 libxcb-icccm4 libxcb-image0 \
libxcb-keysyms1 libxcb-randr0 libxcb-render-util0 libxcb-shape0 libxcb-xinerama0 libxcb-xkb1 \
libxcb-xfixes0 libdbus-1-3 libfontconfig1 libfreetype6 libglib2.0-0 fonts-dejavu-core"
fi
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
