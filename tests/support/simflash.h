/* simflash.h - a simulated NOR flash for the store's tests (zcal_store.h).
 *
 * NOR semantics: an erase sets every bit of one erase block to 1; a program
 * can only clear bits (the new byte is old & data), in whole program units at
 * unit-aligned addresses. The simulation also checks what the store promises
 * its flash: every access inside the simulated range, erases at block starts,
 * programs aligned to units and only over erased bytes. Anything else is
 * counted in `violations` (and the call fails), which the tests require to
 * stay 0.
 *
 * Power cuts: the cut clock counts program and erase calls (0, 1, ...). At
 * the call numbered cut_op the power fails, in the way cut_kind says (before
 * the call changes anything; after some bytes of a program; with one byte
 * partly programmed; with an erase block partly erased, or in a random mix of
 * erased and old bits). From then on every call, reads included, fails and
 * changes nothing, until zt_flash_power_on(). Faults: a given read, program
 * or erase call fails (returns -1, changes nothing), and stuck bits at one
 * address (bits that programming cannot clear, or that erasing cannot set).
 */
#ifndef ZCAL_SIMFLASH_H
#define ZCAL_SIMFLASH_H

#include <stddef.h>
#include <stdint.h>

#include "zcal_store.h"

enum {
    ZT_CUT_NONE = 0,
    ZT_CUT_OP,              /* before call cut_op changes anything */
    ZT_CUT_PROGRAM_BYTES,   /* a program call: its first cut_arg bytes written, then off */
    ZT_CUT_PROGRAM_PARTIAL, /* ... and byte cut_arg with only some of its bits cleared */
    ZT_CUT_ERASE_PREFIX,    /* an erase call: the first cut_arg bytes of the block erased */
    ZT_CUT_ERASE_MIX        /* an erase call: each bit of the block erased or not (seed cut_arg) */
};

/* One program or erase call, as logged. */
typedef struct zt_flash_op {
    int erase;     /* 1 erase, 0 program */
    uint32_t addr; /* absolute address */
    uint32_t len;  /* bytes (the block size for an erase) */
} zt_flash_op;

#define ZT_FLASH_LOG 16

typedef struct zt_flash {
    unsigned char *mem; /* the caller's bytes, the flash at addresses base .. base + size - 1 */
    uint32_t base;
    uint32_t size;
    uint32_t erase_bytes;
    uint32_t unit_bytes;
    /* counters of calls made */
    unsigned long reads, programs, erases;
    unsigned long ops; /* program + erase calls: the cut clock */
    unsigned long violations;
    zt_flash_op log[ZT_FLASH_LOG]; /* the first ZT_FLASH_LOG program and erase calls */
    /* power cut */
    int cut_kind;
    unsigned long cut_op;
    uint32_t cut_arg;
    int off;     /* the power is off */
    int cut_hit; /* the cut happened */
    /* faults: the call of that number (1-based, per kind) fails; 0 never */
    unsigned long fail_read, fail_program, fail_erase;
    /* stuck bits at stuck_addr: stuck1 bits stay 1 when programmed, stuck0 stay 0 when erased */
    uint32_t stuck_addr;
    unsigned char stuck1, stuck0;
} zt_flash;

/* A simulated flash over mem[size], addresses from base, all erased; the
 * counters, cut and faults cleared. */
void zt_flash_init(zt_flash *f, unsigned char *mem, uint32_t base, uint32_t size,
                   uint32_t erase_bytes, uint32_t unit_bytes);
/* Clear counters, log, cut and faults (the contents stay). */
void zt_flash_reset(zt_flash *f);
/* Power back on after a cut (contents stay, the cut is disarmed). */
void zt_flash_power_on(zt_flash *f);
/* A store descriptor for it: slots at base + slot0 and base + slot1, slot_bytes each. */
zcal_flash zt_flash_desc(zt_flash *f, uint32_t slot0, uint32_t slot1, uint32_t slot_bytes);

/* The callbacks (ctx is the zt_flash). */
int zt_flash_read(void *ctx, uint32_t addr, void *dst, uint32_t len);
int zt_flash_program(void *ctx, uint32_t addr, const void *src, uint32_t len);
int zt_flash_erase(void *ctx, uint32_t addr);

#endif
