#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Sourced by the benchmarks that measure ParaView 5.11 as a peer. ParaView is not a dependency
# of Plume: it is installed here, on demand, never by tools/setup.sh.
#   paraview_install           installs paraview, python3-paraview and xvfb when pvbatch is missing
#   paraview_batch SCRIPT ARGS runs pvbatch under a private Xvfb server (ParaView needs X);
#                              the same command as an array, for /usr/bin/time: "${paraview_batch_cmd[@]}"
paraview_install() {
  if command -v pvbatch >/dev/null && command -v xvfb-run >/dev/null &&
     python3 -c 'import sys; sys.path.insert(0, "/usr/lib/python3/dist-packages"); import paraview' 2>/dev/null; then
    return 0
  fi
  echo "installing ParaView 5.11 (paraview, python3-paraview, xvfb) for the peer measurement ..."
  local sudo=""
  [ "$(id -u)" -eq 0 ] || sudo=sudo
  $sudo apt-get update -q
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -q --no-install-recommends \
    paraview python3-paraview xvfb xauth
}
# A display number of our own: other xvfb-run users (the test suite) start at :99, and a server
# that goes away mid-run aborts pvbatch ("bad X server connection").
paraview_batch_cmd=(xvfb-run -a -n "$((200 + RANDOM % 700))" -s "-screen 0 1024x768x24" pvbatch)
paraview_batch() {
  "${paraview_batch_cmd[@]}" "$@"
}
