#!/usr/bin/awk -f
# Worst-case stack of entry points from the disassembly of a linked ELF,
# so that the C library, libm and libgcc routines the library calls (which
# have no -fstack-usage data) are counted too. POSIX awk.
#
#   arm-none-eabi-objdump -d --no-show-raw-insn ELF |
#     awk -f elfstack.awk -v entries="f g" [-v stop="__assert_func abort"] [-v indirect_ok="f g"]
#
# A function's frame is the sum of its push / stmdb sp! / vpush / sub sp,#N
# instructions, and of the Thumb-1 form for large frames, `ldr rX, [pc, #]`
# of a negative literal then `add sp, rX` (an over-estimate when pushes sit
# on separate paths); its
# callees are the targets of bl / blx <label> and of branches to the start
# of another function (tail calls, counted as if nested: again an
# over-estimate). Functions in `stop` (the assertion-failure exit) count 0
# and are listed. Prints "entry NAME BYTES PATH" per entry point; fails on
# recursion, indirect calls (blx reg) and a stack pointer moved by a
# register (dynamic frame) anywhere reachable from an entry point. Indirect
# calls are allowed in the functions named in indirect_ok (the store's,
# which call the caller's flash callbacks): such a callee counts 0 bytes, and
# the entry points that reach one end their line with "+ callbacks".
function hex(s,   i, v, c) {
    v = 0; s = tolower(s); sub(/^0x/, "", s)
    for (i = 1; i <= length(s); i++) { c = index("0123456789abcdef", substr(s, i, 1)); v = v * 16 + c - 1 }
    return v
}
function nregs(list,   n, i, t, a, b, cnt, w) {
    gsub(/[{}]/, "", list); n = split(list, t, ","); cnt = 0
    for (i = 1; i <= n; i++) {
        gsub(/[ \t]/, "", t[i])
        w = (t[i] ~ /^d/ ? 8 : 4)
        if (t[i] ~ /-/) {
            split(t[i], a, "-"); b = a[2]; sub(/^[a-z]+/, "", a[1]); sub(/^[a-z]+/, "", b)
            cnt += (b - a[1] + 1) * w
        } else if (t[i] != "") cnt += w
    }
    return cnt
}
/^[0-9a-f]+ <[^>]+>:$/ {
    cur = $2; sub(/^</, "", cur); sub(/>:$/, "", cur)
    if (!(cur in isfn)) { isfn[cur] = 1; frame[cur] = 0; order[++nf] = cur }
    next
}
cur != "" && /^ *[0-9a-f]+:\t/ {
    n = split($0, f, "\t"); op = f[2]; args = (n >= 3 ? f[3] : "")
    addr = f[1]; gsub(/[ :]/, "", addr)
    if (op == ".word") { word[hex(addr)] = hex(args); next }
    # What each low register holds, as far as the large-frame idiom needs:
    # a literal (ldr rX, [pc, #N] @ (ADDR ...)) or a small constant
    # (movs rX, #imm, then lsls rX, rX, #n). Anything else writing rX
    # forgets it.
    dst = args; sub(/,.*/, "", dst)
    if (op ~ /^ldr(\.w)?$/ && args ~ /\[pc, #[0-9]+\]/ && match($0, /@ \([0-9a-f]+ </)) {
        rk[cur, dst] = "L"; rv[cur, dst] = hex(substr($0, RSTART + 3, RLENGTH - 5))
    } else if (op ~ /^movs?(\.w)?$/ && args ~ /^r[0-9]+, #[0-9]+$/) {
        rk[cur, dst] = "I"; rv[cur, dst] = substr(args, index(args, "#") + 1) + 0
    } else if (op ~ /^lsls?$/ && rk[cur, dst] == "I" && args ~ /^r[0-9]+, r[0-9]+, #[0-9]+$/ && \
               substr(args, length(dst) + 3, length(dst)) == dst) {
        rv[cur, dst] = rv[cur, dst] * 2 ^ (substr(args, index(args, "#") + 1) + 0)
    } else if (op !~ /^(str|cmp|cmn|tst|teq|push|stm|vstr|vpush|vcmp|b|nop|\.word|add$|add\.w$)/ || (op ~ /^add/ && dst != "sp")) {
        delete rk[cur, dst]
    }
    sub(/[ \t]*[;@].*$/, "", args)
    if (op ~ /^push(\.w)?$/ || (op ~ /^stmdb(\.w)?$/ && args ~ /^sp!/) || op ~ /^vpush/ || (op ~ /^vstmdb/ && args ~ /^sp!/)) {
        l = args; sub(/^[^{]*/, "", l); frame[cur] += nregs(l)
    } else if (op ~ /^add(\.w)?$/ && args ~ /^sp, r[0-9]+$/) {
        # Thumb-1 large frames: sp += a negative literal (prologue) or a
        # positive constant (epilogue, ignored).
        r = args; sub(/^sp, /, "", r)
        if (rk[cur, r] == "L") { np = ++npend[cur]; pend[cur, np] = rv[cur, r] }
        else if (rk[cur, r] != "I") dyn[cur] = 1
    } else if (op ~ /^sub(s|w|\.w)?$/ && args ~ /^sp, /) {
        if (match(args, /#[0-9]+/)) frame[cur] += substr(args, RSTART + 1, RLENGTH - 1) + 0
        else dyn[cur] = 1
    } else if (op ~ /^blx?(\.[nw])?$/ || op ~ /^b(eq|ne|cs|cc|hs|lo|mi|pl|vs|vc|hi|ls|ge|lt|gt|le)?(\.[nw])?$/) {
        if (match(args, /<[^>]+>/)) {
            t = substr(args, RSTART + 1, RLENGTH - 2)
            if (t !~ /\+0x/ && t != cur) {
                if (!((cur, t) in hasedge)) { hasedge[cur, t] = 1; succ[cur, ++ns[cur]] = t }
            }
        } else if (op ~ /^blx/) ind[cur] = 1
    }
    next
}
function visit(n,   i, m, w, best, bestm, k, cyc) {
    if (n in stopset) { stopped[n] = 1; return 0 }
    if (color[n] == 2) return worst[n]
    if (color[n] == 1) {
        cyc = n; for (k = depth; k >= 1 && path[k] != n; k--) cyc = path[k] " -> " cyc
        print "elfstack: RECURSION: " n " -> " cyc; bad = 1; return 0
    }
    color[n] = 1; path[++depth] = n
    if (dyn[n]) { print "elfstack: DYNAMIC FRAME in " n; bad = 1 }
    if (ind[n] && !(n in indok)) { print "elfstack: INDIRECT CALL in " n; bad = 1 }
    if (ind[n]) calls_back[n] = 1
    best = 0; bestm = ""
    for (i = 1; i <= ns[n]; i++) { m = succ[n, i]; w = visit(m); if (bestm == "" || w > best) { best = w; bestm = m } }
    depth--; color[n] = 2
    worst[n] = frame[n] + best; via[n] = bestm
    return worst[n]
}
# reaches_callback(n): an indirect call is reachable from n.
function reaches_callback(n,   i) {
    if (n in seenb) return 0
    seenb[n] = 1
    if (calls_back[n]) return 1
    for (i = 1; i <= ns[n]; i++) if (reaches_callback(succ[n, i])) return 1
    return 0
}
END {
    # add sp, rX with a negative literal allocates; a positive one frees.
    for (i = 1; i <= nf; i++) {
        t = order[i]
        for (k = 1; k <= npend[t]; k++) {
            a = pend[t, k]
            if (!(a in word)) { print "elfstack: literal for add sp not found in " t; bad = 1; continue }
            v = word[a]; if (v >= 2147483648) frame[t] += 4294967296 - v
        }
    }
    ns_ = split(stop, sl, " "); for (i = 1; i <= ns_; i++) stopset[sl[i]] = 1
    ni_ = split(indirect_ok, il, " "); for (i = 1; i <= ni_; i++) indok[il[i]] = 1
    ne = split(entries, ent, " ")
    for (e = 1; e <= ne; e++) {
        n = ent[e]
        if (!(n in isfn)) { print "elfstack: entry point not in the image: " n; bad = 1; continue }
        w = visit(n); p = ""; m = n; steps = 0
        while (m != "" && steps++ < 1000) { p = p (p == "" ? "" : " > ") m "(" frame[m] ")"; m = via[m] }
        split("", seenb); cb = reaches_callback(n)
        printf "entry %s %d %s%s\n", n, w, p, (cb ? " + callbacks" : "")
    }
    s = ""; for (t in stopped) s = s " " t
    if (s != "") print "elfstack: not followed (failure exits):" s
    exit bad
}
