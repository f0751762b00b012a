#!/usr/bin/env bash
# Install MuJoCo 3.17.0 (the exact version mujoco-rs 7.0.0 binds) into .mujoco/ of this repo,
# without internet beyond PyPI: the library and its headers ship inside the PyPI wheel
# `mujoco==3.17.0`. Idempotent: a second run with the library in place does nothing.
#
# Result (ignored by git):
#   .mujoco/lib/libmujoco.so.3.17.0   the shared library
#   .mujoco/lib/libmujoco.so          symlink to it (what mujoco-rs's build script looks for)
#   .mujoco/include/mujoco/*.h        the C headers
#
# .cargo/config.toml points MUJOCO_DYNAMIC_LINK_DIR at .mujoco/lib; build.rs adds an rpath to it.
set -euo pipefail

VERSION=3.17.0
# The wheel is pinned by platform and Python tag, so the download is the same file whatever
# Python runs pip. Its sha256 is checked before anything is unpacked.
WHEEL=mujoco-3.17.0-cp311-cp311-manylinux_2_27_x86_64.manylinux_2_28_x86_64.whl
SHA256=d66928d86a2d1b601bbaa4dc11db50214d17d5301bb8afd84721313b67ff0874

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
dest="$root/.mujoco"
lib="$dest/lib/libmujoco.so.$VERSION"

if [[ -f "$lib" && -L "$dest/lib/libmujoco.so" && -f "$dest/include/mujoco/mujoco.h" \
      && -f "$dest/VERSION" && "$(cat "$dest/VERSION")" == "$VERSION $SHA256" ]]; then
  echo "setup-mujoco: MuJoCo $VERSION already in $dest"
  exit 0
fi

if [[ "$(uname -s)-$(uname -m)" != "Linux-x86_64" ]]; then
  echo "setup-mujoco: this script installs the Linux x86_64 wheel; on $(uname -s)-$(uname -m) set MUJOCO_DYNAMIC_LINK_DIR to a MuJoCo $VERSION lib/ folder yourself" >&2
  exit 1
fi

pip_cmd=()
if command -v python3 >/dev/null 2>&1 && python3 -m pip --version >/dev/null 2>&1; then
  pip_cmd=(python3 -m pip)
elif command -v pip3 >/dev/null 2>&1; then
  pip_cmd=(pip3)
elif command -v pip >/dev/null 2>&1; then
  pip_cmd=(pip)
elif [[ "$(id -u)" == 0 ]] && command -v apt-get >/dev/null 2>&1; then
  echo "setup-mujoco: no pip here; installing Debian's python3-pip"
  apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq python3-pip >/dev/null
  pip_cmd=(python3 -m pip)
else
  echo "setup-mujoco: pip is needed to fetch the mujoco==$VERSION wheel from PyPI (apt-get install python3-pip)" >&2
  exit 1
fi

tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT

echo "setup-mujoco: downloading $WHEEL from PyPI"
"${pip_cmd[@]}" download --quiet --no-deps --only-binary=:all: \
  --platform manylinux_2_27_x86_64 --python-version 3.11 --implementation cp --abi cp311 \
  -d "$tmp" "mujoco==$VERSION"

whl="$tmp/$WHEEL"
if [[ ! -f "$whl" ]]; then
  echo "setup-mujoco: pip did not produce $WHEEL (got: $(ls "$tmp"))" >&2
  exit 1
fi
got="$(sha256sum "$whl" | cut -d' ' -f1)"
if [[ "$got" != "$SHA256" ]]; then
  echo "setup-mujoco: sha256 mismatch for $WHEEL: expected $SHA256, got $got" >&2
  exit 1
fi

# A wheel is a zip file; python's zipfile is always there where pip is.
python3 - "$whl" "$tmp/unpacked" <<'PY'
import sys, zipfile
names = [n for n in zipfile.ZipFile(sys.argv[1]).namelist()
         if n == "mujoco/libmujoco.so.3.17.0" or n.startswith("mujoco/include/mujoco/")]
zipfile.ZipFile(sys.argv[1]).extractall(sys.argv[2], members=names)
PY

# Build the result beside the destination and swap it in at once, so an interrupted run
# never leaves a half-installed library behind.
stage="$root/.mujoco.partial"
rm -rf "$stage"
mkdir -p "$stage/lib" "$stage/include"
mv "$tmp/unpacked/mujoco/libmujoco.so.$VERSION" "$stage/lib/"
mv "$tmp/unpacked/mujoco/include/mujoco" "$stage/include/"
ln -s "libmujoco.so.$VERSION" "$stage/lib/libmujoco.so"
echo "$VERSION $SHA256" > "$stage/VERSION"
rm -rf "$dest"
mv "$stage" "$dest"
echo "setup-mujoco: MuJoCo $VERSION installed in $dest"
