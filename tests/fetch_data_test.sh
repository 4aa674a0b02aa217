#!/usr/bin/env bash
# cmake/fetch_data.sh against local file:// mirrors (these machines have no internet):
# a generated mirror and manifest (everywhere), a corrupted download (refused, nothing
# left behind), and the real manifest against ../shared/data where that folder exists.
#   tests/fetch_data_test.sh SOURCE_DIR SHARED_DATA_DIR
set -euo pipefail
script="$1/cmake/fetch_data.sh"
shared="$2"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAILED: $*" >&2; exit 1; }

mkdir -p "$tmp/mirror" "$tmp/out"
printf 'first volume' > "$tmp/mirror/a.nrrd"
printf 'second volume' > "$tmp/mirror/b.nrrd"
{
  echo "# a comment line"
  for f in a.nrrd b.nrrd; do echo "$(sha256sum "$tmp/mirror/$f" | cut -d' ' -f1) $f https://example.org/$f"; done
} > "$tmp/manifest.txt"

"$script" "$tmp/out" --base-url "file://$tmp/mirror" --manifest "$tmp/manifest.txt" > "$tmp/log"
cmp "$tmp/mirror/a.nrrd" "$tmp/out/a.nrrd" || fail "a.nrrd differs"
cmp "$tmp/mirror/b.nrrd" "$tmp/out/b.nrrd" || fail "b.nrrd differs"
DTVR_DATA="$tmp/out" DTVR_DATA_URL="file://$tmp/mirror" "$script" --manifest "$tmp/manifest.txt" > "$tmp/log"
grep -q "a.nrrd: present" "$tmp/log" || fail "a second run fetched again: $(cat "$tmp/log")"

printf 'tampered' > "$tmp/mirror/b.nrrd"
rm "$tmp/out/b.nrrd"
if "$script" "$tmp/out" --base-url "file://$tmp/mirror" --manifest "$tmp/manifest.txt" 2> "$tmp/err" > /dev/null; then
  fail "a wrong checksum was accepted"
fi
grep -q "b.nrrd: sha256 .* does not match" "$tmp/err" || fail "unexpected error: $(cat "$tmp/err")"
[ ! -e "$tmp/out/b.nrrd" ] || fail "the bad download was kept"
[ -z "$(ls "$tmp/out" | grep part || true)" ] || fail "a partial file was left"
if "$script" "$tmp/out" --base-url "file://$tmp/nowhere" --manifest "$tmp/manifest.txt" 2> "$tmp/err" > /dev/null; then
  fail "a missing mirror was accepted"
fi

if [ -d "$shared" ]; then
  "$script" "$tmp/real" --base-url "file://$shared" > "$tmp/log"
  [ "$(ls "$tmp/real" | wc -l)" -eq "$(grep -c '^[0-9a-f]' "$1/cmake/data_manifest.txt")" ] || fail "not every volume"
else
  echo "note: $shared is absent; the real manifest was not checked"
fi
echo "fetch_data.sh: ok"
