#!/bin/sh
# test_memlimit.sh UMBRA [SANITIZED] -- the memory check counts ulimit -v
# (RLIMIT_AS) and ulimit -d (RLIMIT_DATA), not only MemAvailable (issue 26,
# item 8): a volume or image beyond the limit is refused before anything
# is allocated, with a message that names the limit; what fits still
# renders. Skipped (77) in sanitizer builds, whose runtimes reserve
# terabytes of address space.
case "$1" in /*) umbra="$1" ;; *) umbra="$(pwd)/$1" ;; esac
if [ "$2" = ON ] || [ "$2" = 1 ] || ldd "$umbra" 2>/dev/null | grep -q -e libasan -e libtsan; then
  echo "test_memlimit: SKIP: a sanitizer build"
  exit 77
fi
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fails=0; checks=0
ok() { checks=$((checks+1)); if ! eval "$1"; then fails=$((fails+1)); echo "FAILED: $2" >&2; fi; }

printf '\000\001\002\003\004\005\006\007\010\011\012\013' > "$tmp/v.raw"
# 768 MiB of zeros that take no disk.
truncate -s $((1024 * 1024 * 768)) "$tmp/big.raw"
big="--raw 1024,1024,768,uint8"

for lim in v d; do
  (ulimit -$lim 400000 && exec "$umbra" info "$tmp/big.raw" $big) > "$tmp/out" 2> "$tmp/err"; rc=$?
  ok '[ $rc -eq 1 ] && [ "$(wc -l < "$tmp/err")" -eq 1 ] && grep -q "would need.*ulimit -$lim" "$tmp/err"' \
     "ulimit -$lim 400000: a 768 MiB volume refused, naming the limit (status $rc: $(cat "$tmp/err"))"
  (ulimit -$lim 400000 && exec "$umbra" render "$tmp/v.raw" --raw 3,2,2,uint8 -o "$tmp/img.png" --size 8192x8192) \
    > "$tmp/out" 2> "$tmp/err"; rc=$?
  ok '[ $rc -eq 1 ] && grep -q "8192x8192 image would need.*ulimit -$lim" "$tmp/err" && [ ! -e "$tmp/img.png" ]' \
     "ulimit -$lim 400000: a 1 GiB image refused, naming the limit (status $rc: $(cat "$tmp/err"))"
  (ulimit -$lim 400000 && exec "$umbra" render "$tmp/v.raw" --raw 3,2,2,uint8 -o "$tmp/ok.png" --size 64x64) \
    > "$tmp/out" 2> "$tmp/err"; rc=$?
  ok '[ $rc -eq 0 ] && [ -s "$tmp/ok.png" ]' "ulimit -$lim 400000: what fits still renders (status $rc: $(cat "$tmp/err"))"
  rm -f "$tmp/ok.png"
done

echo "test_memlimit: $checks checks, $fails failed"
[ $fails -eq 0 ]
