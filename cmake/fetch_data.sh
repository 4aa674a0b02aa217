#!/usr/bin/env bash
# Downloads the sample volumes that scenes/*.json name as "$DTVR_DATA/NAME" into a folder,
# checking each file's sha256 against cmake/data_manifest.txt; then
#   export DTVR_DATA=DIR
# makes every scene find them (docs/data.md).
#
#   cmake/fetch_data.sh [DIR] [--base-url URL] [--manifest FILE]
#
# DIR defaults to $DTVR_DATA. Each file is fetched from URL/NAME (URL defaults to
# $DTVR_DATA_URL); curl takes http(s):// and file:// alike. A file already in DIR with the
# right checksum is kept; a download with the wrong one is deleted and the script fails,
# so DIR never holds a file that does not match the manifest.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
dest="${DTVR_DATA:-}"
base="${DTVR_DATA_URL:-}"
manifest="$here/data_manifest.txt"

die() { echo "fetch_data.sh: error: $*" >&2; exit 1; }

while [ $# -gt 0 ]; do
  case "$1" in
    --base-url) [ $# -ge 2 ] || die "--base-url: missing value"; base="$2"; shift 2 ;;
    --manifest) [ $# -ge 2 ] || die "--manifest: missing value"; manifest="$2"; shift 2 ;;
    -h|--help) sed -n '2,13p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; exit 0 ;;
    -*) die "unknown option $1" ;;
    *) dest="$1"; shift ;;
  esac
done
[ -n "$dest" ] || die "name the folder to fill (or set DTVR_DATA)"
[ -n "$base" ] || die "no source: give --base-url URL or set DTVR_DATA_URL (data_manifest.txt lists the originals)"
[ -f "$manifest" ] || die "$manifest: no such manifest"
command -v curl >/dev/null || die "curl is not installed"
mkdir -p "$dest"

sha_of() { sha256sum "$1" | cut -d' ' -f1; }

# fetch SHA NAME: DIR/NAME with that checksum, or a failure with nothing left behind.
fetch() {
  local sha="$1" name="$2" target="$dest/$2"
  if [ -f "$target" ] && [ "$(sha_of "$target")" = "$sha" ]; then
    echo "$name: present"
    return 0
  fi
  local part="$target.part.$$"
  trap 'rm -f "$part"' EXIT
  curl --fail --silent --show-error --location --output "$part" "${base%/}/$name" || die "$name: download from ${base%/}/$name failed"
  local got
  got="$(sha_of "$part")"
  if [ "$got" != "$sha" ]; then
    rm -f "$part"
    die "$name: sha256 $got does not match the manifest's $sha"
  fi
  mv -f "$part" "$target"
  trap - EXIT
  echo "$name: fetched"
}

while read -r sha name _; do
  case "$sha" in ''|'#'*) continue ;; esac
  fetch "$sha" "$name"
done < "$manifest"
echo "done: export DTVR_DATA=$(cd "$dest" && pwd)"
