#!/usr/bin/awk -f
# Instructions per function from the icount plugin's profile lines.
#
#   arm-none-eabi-nm -n --defined-only ELF > syms
#   awk -f profile.awk syms ICOUNT-FILE     (POSIX awk)
#
# Each "tb ADDR N" line is credited to the function whose symbol is the
# highest at or below ADDR (a translation block never crosses a function:
# it ends at every branch). Prints the functions by share, largest first,
# as "NAME INSTRUCTIONS PERCENT", and "sum N".
function hex(s,   i, v, c) {
    v = 0; s = tolower(s); sub(/^0x/, "", s)
    for (i = 1; i <= length(s); i++) { c = index("0123456789abcdef", substr(s, i, 1)); v = v * 16 + c - 1 }
    return v
}
FNR == NR {
    if (NF == 3 && $2 ~ /^[tTwW]$/ && $3 !~ /^\$/) { ns++; addr[ns] = hex($1); name[ns] = $3 }
    next
}
$1 == "tb" {
    a = hex($2); lo = 1; hi = ns; f = 0
    while (lo <= hi) { mid = int((lo + hi) / 2); if (addr[mid] <= a) { f = mid; lo = mid + 1 } else hi = mid - 1 }
    fn = (f ? name[f] : "?"); cnt[fn] += $3; sum += $3
}
END {
    n = 0; for (k in cnt) { n++; key[n] = k }
    for (i = 2; i <= n; i++) { v = key[i]; j = i - 1; while (j >= 1 && cnt[key[j]] < cnt[v]) { key[j + 1] = key[j]; j-- } key[j + 1] = v }
    for (i = 1; i <= n; i++) printf "%s %d %.1f\n", key[i], cnt[key[i]], (sum ? 100 * cnt[key[i]] / sum : 0)
    printf "sum %d\n", sum
}
