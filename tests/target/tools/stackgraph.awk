#!/usr/bin/awk -f
# Worst-case stack of entry points, and call-graph cycles, from GCC's
# -fcallgraph-info=su output (.ci files, VCG text). POSIX awk (mawk, gawk).
#
#   awk -f stackgraph.awk [-v entries="f g h"] [-v indirect_ok="src/x.c ..."] FILE.ci...
#
# Every function with a frame size is a node; calls are edges; a callee
# with no frame size in any file is "outside the graph" (libc, libm,
# libgcc: GCC has no .su data for them) and counts 0 bytes here, so the
# figure for an entry point is the library's own worst path plus whatever
# those callees use; each entry point's list of them is printed.
#
# Prints, per entry point (or, without entries, nothing but the checks):
#   entry <name> <bytes> <path f(frame) > g(frame) ...> | outside: a b c
# and fails (exit 1) on: a cycle (recursion, direct or mutual), an indirect
# call (a function pointer hides the graph), a frame of dynamic size, an
# entry point that is not defined. Indirect calls are allowed only in the
# functions of the source files listed in indirect_ok (the store's flash
# callbacks, src/store.c): the callee is the caller's and counts 0 bytes
# here, and the entry points that reach one list "callbacks" among their
# outside callees.
function unq(s) { sub(/^"/, "", s); sub(/"$/, "", s); return s }
function field(line, key,   i, s) {
    i = index(line, key ": \"")
    if (i == 0) return ""
    s = substr(line, i + length(key) + 3)
    i = index(s, "\"")
    return substr(s, 1, i - 1)
}
/^node:/ {
    t = field($0, "title"); lab = field($0, "label")
    if (!(t in known)) { known[t] = 1; order[++nnodes] = t }
    if (match(lab, /[0-9]+ bytes \([a-z,]+\)/)) {
        s = substr(lab, RSTART, RLENGTH)
        split(s, parts, " ")
        frame[t] = parts[1] + 0
        kind[t] = parts[3]
        gsub(/[()]/, "", kind[t])
        defined[t] = 1
        n = split(lab, lp, "\\\\n"); where[t] = (n >= 2 ? lp[2] : "")
    }
    next
}
/^edge:/ {
    a = field($0, "sourcename"); b = field($0, "targetname")
    if (!((a, b) in hasedge)) { hasedge[a, b] = 1; succ[a, ++nsucc[a]] = b }
    if (!(b in known)) { known[b] = 1; order[++nnodes] = b }
    next
}
# visit(n): worst stack from n, memoised; records cycles on the way.
function visit(n,   i, m, w, best, bestm, k, cyc) {
    if (color[n] == 2) return worst[n]
    if (color[n] == 1) {
        cyc = n
        for (k = depth; k >= 1 && path[k] != n; k--) cyc = path[k] " -> " cyc
        cyc = n " -> " cyc
        if (!(cyc in seen_cycle)) { seen_cycle[cyc] = 1; cycles[++ncycles] = cyc }
        return 0
    }
    color[n] = 1; path[++depth] = n
    best = 0; bestm = ""
    for (i = 1; i <= nsucc[n]; i++) {
        m = succ[n, i]
        w = visit(m)
        if (bestm == "" || w > best) { best = w; bestm = m }
    }
    depth--; color[n] = 2
    worst[n] = (n in defined ? frame[n] : 0) + best
    via[n] = bestm
    return worst[n]
}
# allowed(w): the location w ("src/x.c:12:3") lies in a file of indirect_ok.
function allowed(w,   n, i, f) {
    n = split(indirect_ok, f, " ")
    for (i = 1; i <= n; i++) if (index(w, f[i] ":") == 1) return 1
    return 0
}
# reach(n, tag): mark everything reachable from n with tag.
function reach(n, tag,   i) {
    if (mark[n] == tag) return
    mark[n] = tag
    for (i = 1; i <= nsucc[n]; i++) reach(succ[n, i], tag)
}
END {
    bad = 0
    for (i = 1; i <= nnodes; i++) visit(order[i])
    for (i = 1; i <= ncycles; i++) { print "stackgraph: RECURSION: " cycles[i]; bad = 1 }
    for (i = 1; i <= nnodes; i++) {
        t = order[i]
        if ((t in defined) && kind[t] != "static" && kind[t] != "dynamic,bounded") {
            print "stackgraph: DYNAMIC FRAME: " t " (" where[t] ") " kind[t]; bad = 1
        }
        if (t in defined) for (k = 1; k <= nsucc[t]; k++) if (succ[t, k] == "__indirect_call" && !allowed(where[t])) {
            print "stackgraph: INDIRECT CALL in " t " (" where[t] ")"; bad = 1
        }
    }
    ne = split(entries, ent, " ")
    for (e = 1; e <= ne; e++) {
        n = ent[e]
        if (!(n in defined)) { print "stackgraph: entry point not defined: " n; bad = 1; continue }
        p = ""; m = n; steps = 0
        while (m != "" && steps++ < 1000) {
            p = p (p == "" ? "" : " > ") m "(" (m in defined ? frame[m] : "?") ")"
            m = via[m]
        }
        reach(n, "e" e)
        out = ""
        for (i = 1; i <= nnodes; i++) {
            t = order[i]
            if (mark[t] == "e" e && !(t in defined)) out = out " " (t == "__indirect_call" ? "callbacks" : t)
        }
        printf "entry %s %d %s |outside:%s\n", n, worst[n], p, (out == "" ? " none" : out)
    }
    exit bad
}
