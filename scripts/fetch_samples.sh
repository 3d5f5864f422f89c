#!/bin/sh
# Extract OpenCV's sample chessboard images (left01..14.jpg, right01..14.jpg)
# from Debian's opencv-doc package into DIR, without installing the package.
# The .deb (~95 MB) is downloaded once into build/cache and then reused.
set -eu
dir=${1:-build/data/opencv}
[ -f "$dir/left01.jpg" ] && [ -f "$dir/right14.jpg" ] && exit 0
src=/usr/share/doc/opencv-doc/examples/data
mkdir -p "$dir"
if [ -f "$src/left01.jpg" ]; then
  cp "$src"/left[0-9]*.jpg "$src"/right[0-9]*.jpg "$dir"/
  exit 0
fi
cache=build/cache
mkdir -p "$cache"
deb=$(ls "$cache"/opencv-doc_*.deb 2>/dev/null | head -n 1 || true)
if [ -z "$deb" ]; then
  echo "fetch_samples: downloading opencv-doc (~95 MB) for the sample images" >&2
  (cd "$cache" && apt-get download opencv-doc >&2 2>.apt.err) || {
    apt-get update -qq >&2 || true
    (cd "$cache" && apt-get download opencv-doc >&2)
  }
  deb=$(ls "$cache"/opencv-doc_*.deb | head -n 1)
fi
tmp="$dir/.x"
rm -rf "$tmp"; mkdir -p "$tmp"
dpkg-deb --fsys-tarfile "$deb" | tar -x -C "$tmp" --wildcards \
  './usr/share/doc/opencv-doc/examples/data/left[0-9]*.jpg' \
  './usr/share/doc/opencv-doc/examples/data/right[0-9]*.jpg'
mv "$tmp"/usr/share/doc/opencv-doc/examples/data/*.jpg "$dir"/
rm -rf "$tmp"
n=$(ls "$dir"/*.jpg | wc -l)
echo "fetch_samples: $n images in $dir" >&2
