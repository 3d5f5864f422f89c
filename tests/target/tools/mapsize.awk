#!/usr/bin/awk -f
# The library's share of a linked program, from its GNU ld map file
# (-Wl,-Map=...). POSIX awk (mawk, gawk).
#
#   awk -f mapsize.awk -v prog=NAME [-v top=N] PROGRAM.map
#
# Counts the input sections the linker kept (the memory map part of the
# file; the discarded ones are listed before it), by where they come from:
#   zcal     members of libzcal.a: .text* + .rodata* is the library's flash,
#            .data* + .bss* its RAM (0 by the library rules);
#   runtime  members of the C and maths libraries (libc, libm, libgcc, ...)
#            that the library's references brought in: a member the map's
#            first part says was "included to satisfy reference by" a
#            libzcal.a member or by another member so brought in (the
#            linker names one referrer per member, the first it met: a
#            routine the program itself calls first is the program's);
#   the rest (start-up code, the program, the rest of the C library).
# Alignment padding (*fill*) between input sections is not counted.
#
# Prints
#   fp PROG zcal FLASH RAM            flash = zcal .text + .rodata (bytes)
#   fp PROG runtime BYTES NAMES       .text + .rodata of the runtime members
#   fp PROG image BYTES               every kept .text + .rodata input section
#   fpobj PROG OBJECT BYTES           per libzcal.a member, largest first
#   fpfn PROG BYTES SECTION OBJECT    the top largest zcal input sections
#                                     (a function, .text.NAME, or a table)
function kind(f) {
    if (f ~ /libzcal\.a\(/) return "zcal"
    if (f ~ /\.a\(/) return "lib"
    return "prog"
}
function member(f,   m) {
    m = f
    sub(/^.*\(/, "", m); sub(/\)$/, "", m)
    return m
}
function libname(f,   m) {
    m = f
    sub(/\(.*$/, "", m); sub(/^.*\//, "", m)
    return m
}
function count(sec, size, f,   k) {
    if (size == 0) return
    flashy = (sec ~ /^\.(text|rodata)/)
    ram = (sec ~ /^\.(data|bss)/)
    if (!flashy && !ram) return
    k = kind(f)
    if (flashy) image += size
    if (k == "zcal") {
        if (flashy) {
            zflash += size
            objsz[member(f)] += size
            nsec++; ssize[nsec] = size; sname[nsec] = sec; sobj[nsec] = member(f)
        } else {
            zram += size
        }
    } else if (k == "lib" && flashy) {
        libsec[f] += size
    }
}
function hex(s,   v, i, h) {
    v = 0; h = tolower(s); sub(/^0x/, "", h)
    for (i = 1; i <= length(h); i++) v = v * 16 + index("0123456789abcdef", substr(h, i, 1)) - 1
    return v
}
BEGIN { part = 0; if (top == "") top = 12 }
/^Archive member included/ { part = 1; next }
/^(Discarded input sections|Memory Configuration)/ { part = 2; next }
/^Linker script and memory map/ { part = 3; next }
part == 1 {
    # "member\n<spaces>referrer (symbol)", or both on one line
    if ($0 ~ /^[^ \t]/) {
        pend = $1
        if (NF >= 3) { by[pend] = $2; pend = "" }
        next
    }
    if (pend != "" && NF >= 2) { by[pend] = $1; pend = "" }
    next
}
part == 3 {
    # An input section: " .name ADDR SIZE FILE", or " .name" then the rest
    # on the next line. Output sections start in column 1; " *fill*" and
    # script lines (" *(...)") are not input sections.
    if (held != "") {
        if ($1 ~ /^0x/ && NF >= 3) count(held, hex($2), $3)
        held = ""
    }
    if ($0 ~ /^ \.[^ ]/) {
        if (NF >= 4 && $2 ~ /^0x/) count($1, hex($3), $4)
        else if (NF == 1) held = $1
    }
    next
}
END {
    # Members brought in by the library: the closure over "referenced by".
    for (m in by) if (by[m] ~ /libzcal\.a\(/) pulled[m] = 1
    for (pass = 0; pass < 1000; pass++) {
        grew = 0
        for (m in by) if (!(m in pulled) && (by[m] in pulled)) { pulled[m] = 1; grew = 1 }
        if (!grew) break
    }
    rt = 0; names = ""
    for (f in libsec) if ((f in pulled) && libsec[f] > 0) {
        rt += libsec[f]
        rtn[++nrt] = libname(f) ":" member(f) "=" libsec[f]
    }
    # insertion sort of the names, for a stable line
    for (i = 2; i <= nrt; i++) { v = rtn[i]; for (j = i - 1; j >= 1 && rtn[j] > v; j--) rtn[j + 1] = rtn[j]; rtn[j + 1] = v }
    for (i = 1; i <= nrt; i++) names = names (i > 1 ? " " : "") rtn[i]
    printf "fp %s zcal %d %d\n", prog, zflash, zram
    printf "fp %s runtime %d %s\n", prog, rt, (names == "" ? "none" : names)
    printf "fp %s image %d\n", prog, image
    no = 0
    for (o in objsz) { no++; on[no] = o }
    for (i = 2; i <= no; i++) { v = on[i]; for (j = i - 1; j >= 1 && objsz[on[j]] < objsz[v]; j--) on[j + 1] = on[j]; on[j + 1] = v }
    for (i = 1; i <= no; i++) printf "fpobj %s %s %d\n", prog, on[i], objsz[on[i]]
    # the largest sections: top passes of a selection (n is small)
    for (k = 1; k <= top && k <= nsec; k++) {
        b = 0
        for (i = 1; i <= nsec; i++) if (!(i in done) && (b == 0 || ssize[i] > ssize[b])) b = i
        done[b] = 1
        printf "fpfn %s %d %s %s\n", prog, ssize[b], sname[b], sobj[b]
    }
}
