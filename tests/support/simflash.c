/* simflash.c - the simulated NOR flash of simflash.h. */
#include "simflash.h"

#include <string.h>

void zt_flash_reset(zt_flash *f)
{
    f->reads = f->programs = f->erases = f->ops = f->violations = 0;
    memset(f->log, 0, sizeof f->log);
    f->cut_kind = ZT_CUT_NONE;
    f->cut_op = 0;
    f->cut_arg = 0;
    f->off = 0;
    f->cut_hit = 0;
    f->fail_read = f->fail_program = f->fail_erase = 0;
    f->stuck_addr = 0;
    f->stuck1 = f->stuck0 = 0;
}

void zt_flash_init(zt_flash *f, unsigned char *mem, uint32_t base, uint32_t size,
                   uint32_t erase_bytes, uint32_t unit_bytes)
{
    f->mem = mem;
    f->base = base;
    f->size = size;
    f->erase_bytes = erase_bytes;
    f->unit_bytes = unit_bytes;
    memset(mem, 0xFF, size);
    zt_flash_reset(f);
}

void zt_flash_power_on(zt_flash *f)
{
    f->off = 0;
    f->cut_kind = ZT_CUT_NONE;
}

zcal_flash zt_flash_desc(zt_flash *f, uint32_t slot0, uint32_t slot1, uint32_t slot_bytes)
{
    zcal_flash d;
    d.ctx = f;
    d.read = zt_flash_read;
    d.program = zt_flash_program;
    d.erase = zt_flash_erase;
    d.erase_bytes = f->erase_bytes;
    d.unit_bytes = f->unit_bytes;
    d.slot_addr[0] = f->base + slot0;
    d.slot_addr[1] = f->base + slot1;
    d.slot_bytes = slot_bytes;
    return d;
}

/* [addr, addr + len) inside the simulated range: its offset in mem, or -1. */
static long sim_offset(const zt_flash *f, uint32_t addr, uint32_t len)
{
    if (addr < f->base || addr - f->base > f->size || len > f->size - (addr - f->base)) {
        return -1;
    }
    return (long)(addr - f->base);
}

/* A small deterministic generator for the partial states (xorshift32). */
static uint32_t sim_rand(uint32_t *s)
{
    uint32_t x = *s ? *s : 0x9E3779B9u;
    x ^= x << 13;
    x ^= x >> 17;
    x ^= x << 5;
    *s = x;
    return x;
}

/* The power fails at this call (kind and clock match): mark it off. */
static int sim_cut_now(zt_flash *f)
{
    if (f->cut_kind == ZT_CUT_NONE || f->ops != f->cut_op) {
        return 0;
    }
    f->off = 1;
    f->cut_hit = 1;
    return 1;
}

/* Program one byte with NOR semantics and the stuck bits. */
static void sim_program_byte(zt_flash *f, long at, unsigned char v)
{
    unsigned char nv = (unsigned char)(f->mem[at] & v);
    if ((uint32_t)at + f->base == f->stuck_addr) {
        nv = (unsigned char)(nv | (f->mem[at] & f->stuck1));
    }
    f->mem[at] = nv;
}

/* Byte k of a program cut by ZT_CUT_PROGRAM_PARTIAL: only some of the bits
 * to clear are cleared (a non-empty proper subset when there are two or more). */
static void sim_partial_byte(zt_flash *f, long at, unsigned char v, uint32_t seed)
{
    const unsigned char clear = (unsigned char)(f->mem[at] & (unsigned char)~v);
    uint32_t s = seed * 2654435761u + 1u;
    unsigned char some = (unsigned char)(clear & (unsigned char)sim_rand(&s));
    unsigned tries;
    for (tries = 0; tries < 16 && (some == 0 || some == clear); ++tries) {
        some = (unsigned char)(clear & (unsigned char)sim_rand(&s));
    }
    if (some == clear) {
        some = (unsigned char)(clear & (unsigned char)(clear - 1u)); /* drop the lowest bit */
    }
    sim_program_byte(f, at, (unsigned char)~some);
}

int zt_flash_read(void *ctx, uint32_t addr, void *dst, uint32_t len)
{
    zt_flash *f = (zt_flash *)ctx;
    const long at = sim_offset(f, addr, len);
    f->reads++;
    if (f->off || (f->fail_read != 0 && f->reads == f->fail_read)) {
        return -1;
    }
    if (at < 0 || dst == NULL) {
        f->violations++;
        return -1;
    }
    memcpy(dst, &f->mem[at], len);
    return 0;
}

int zt_flash_program(void *ctx, uint32_t addr, const void *src, uint32_t len)
{
    zt_flash *f = (zt_flash *)ctx;
    const unsigned char *s = (const unsigned char *)src;
    const long at = sim_offset(f, addr, len);
    uint32_t i, n = len;
    f->programs++;
    if (f->off || (f->fail_program != 0 && f->programs == f->fail_program)) {
        return -1;
    }
    if (at < 0 || src == NULL || len == 0 || (addr - f->base) % f->unit_bytes != 0 ||
        len % f->unit_bytes != 0) {
        f->violations++;
        return -1;
    }
    for (i = 0; i < len; ++i) {
        if (f->mem[at + (long)i] != 0xFF) {
            f->violations++; /* programming over bytes not erased */
            return -1;
        }
    }
    if (f->ops < ZT_FLASH_LOG) {
        f->log[f->ops].erase = 0;
        f->log[f->ops].addr = addr;
        f->log[f->ops].len = len;
    }
    if (sim_cut_now(f)) {
        const int bytes = f->cut_kind == ZT_CUT_PROGRAM_BYTES || f->cut_kind == ZT_CUT_PROGRAM_PARTIAL;
        n = (bytes && f->cut_arg < len) ? f->cut_arg : 0;
    }
    f->ops++;
    for (i = 0; i < n; ++i) {
        sim_program_byte(f, at + (long)i, s[i]);
    }
    if (f->off) {
        if (f->cut_kind == ZT_CUT_PROGRAM_PARTIAL && n < len) {
            sim_partial_byte(f, at + (long)n, s[n], f->cut_arg);
        }
        return -1;
    }
    return 0;
}

int zt_flash_erase(void *ctx, uint32_t addr)
{
    zt_flash *f = (zt_flash *)ctx;
    const long at = sim_offset(f, addr, f->erase_bytes);
    uint32_t i, n = f->erase_bytes;
    f->erases++;
    if (f->off || (f->fail_erase != 0 && f->erases == f->fail_erase)) {
        return -1;
    }
    if (at < 0 || (addr - f->base) % f->erase_bytes != 0) {
        f->violations++;
        return -1;
    }
    if (f->ops < ZT_FLASH_LOG) {
        f->log[f->ops].erase = 1;
        f->log[f->ops].addr = addr;
        f->log[f->ops].len = f->erase_bytes;
    }
    if (sim_cut_now(f)) {
        n = 0;
        if (f->cut_kind == ZT_CUT_ERASE_PREFIX && f->cut_arg < f->erase_bytes) {
            n = f->cut_arg;
        } else if (f->cut_kind == ZT_CUT_ERASE_MIX) {
            uint32_t s = f->cut_arg * 2246822519u + 7u;
            for (i = 0; i < f->erase_bytes; ++i) {
                f->mem[at + (long)i] = (unsigned char)(f->mem[at + (long)i] | (unsigned char)sim_rand(&s));
            }
        }
    }
    f->ops++;
    for (i = 0; i < n; ++i) {
        f->mem[at + (long)i] = 0xFF;
    }
    if (f->stuck_addr - addr < f->erase_bytes && f->stuck_addr >= addr) {
        f->mem[f->stuck_addr - f->base] = (unsigned char)(f->mem[f->stuck_addr - f->base] & (unsigned char)~f->stuck0);
    }
    return f->off ? -1 : 0;
}
