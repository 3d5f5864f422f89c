/*
 * QEMU TCG plugin: exact count of guest instructions executed.
 *
 *   qemu-system-arm ... -plugin build/target/icount.so,out=FILE[,mark=ADDR]
 *
 * Counts every executed instruction (an inline add per translation block,
 * so a run is as fast as without the plugin and gives the same count every
 * time). With mark=ADDR (hex, the address of zt_mark() in the guest,
 * Thumb bit cleared) it also appends a line "mark <count>" to FILE each
 * time that address executes; the differences between consecutive marks
 * are the instructions executed between the guest's zt_mark() calls
 * (exact: both counts are taken at the same point of zt_mark's block). At
 * exit it appends "total <count>".
 *
 * With profile=I-J as well, it counts, per translation block, the
 * instructions executed between the I-th and the J-th execution of the mark
 * (1-based), and appends "tb <address> <instructions>" lines at exit for
 * tools/profile.awk to sum per function (slower: a callback per block).
 *
 * QEMU 7.2 as packaged by Debian ships neither plugins nor qemu-plugin.h,
 * so the few declarations used are written out here; they follow
 * include/qemu/qemu-plugin.h of QEMU 7.2 (plugin API version 1).
 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ---- from qemu-plugin.h (API version 1) --------------------------------- */
typedef uint64_t qemu_plugin_id_t;
typedef struct qemu_info_t qemu_info_t; /* not looked at */
struct qemu_plugin_tb;
struct qemu_plugin_insn;
enum qemu_plugin_cb_flags { QEMU_PLUGIN_CB_NO_REGS, QEMU_PLUGIN_CB_R_REGS, QEMU_PLUGIN_CB_RW_REGS };
enum qemu_plugin_op { QEMU_PLUGIN_INLINE_ADD_U64 };
typedef void (*qemu_plugin_vcpu_tb_trans_cb_t)(qemu_plugin_id_t id, struct qemu_plugin_tb *tb);
typedef void (*qemu_plugin_vcpu_udata_cb_t)(unsigned int vcpu_index, void *userdata);
typedef void (*qemu_plugin_udata_cb_t)(qemu_plugin_id_t id, void *userdata);

uint64_t qemu_plugin_tb_vaddr(const struct qemu_plugin_tb *tb);
void qemu_plugin_register_vcpu_tb_exec_cb(struct qemu_plugin_tb *tb, qemu_plugin_vcpu_udata_cb_t cb,
                                          enum qemu_plugin_cb_flags flags, void *userdata);

void qemu_plugin_register_vcpu_tb_trans_cb(qemu_plugin_id_t id, qemu_plugin_vcpu_tb_trans_cb_t cb);
void qemu_plugin_register_vcpu_tb_exec_inline(struct qemu_plugin_tb *tb, enum qemu_plugin_op op,
                                              void *ptr, uint64_t imm);
size_t qemu_plugin_tb_n_insns(const struct qemu_plugin_tb *tb);
struct qemu_plugin_insn *qemu_plugin_tb_get_insn(const struct qemu_plugin_tb *tb, size_t idx);
uint64_t qemu_plugin_insn_vaddr(const struct qemu_plugin_insn *insn);
void qemu_plugin_register_vcpu_insn_exec_cb(struct qemu_plugin_insn *insn,
                                            qemu_plugin_vcpu_udata_cb_t cb,
                                            enum qemu_plugin_cb_flags flags, void *userdata);
void qemu_plugin_register_atexit_cb(qemu_plugin_id_t id, qemu_plugin_udata_cb_t cb,
                                    void *userdata);
void qemu_plugin_outs(const char *string);

#define QEMU_PLUGIN_EXPORT __attribute__((visibility("default")))
QEMU_PLUGIN_EXPORT int qemu_plugin_version = 1;
QEMU_PLUGIN_EXPORT int qemu_plugin_install(qemu_plugin_id_t id, const qemu_info_t *info,
                                           int argc, char **argv);
/* -------------------------------------------------------------------------- */

static uint64_t insns;       /* executed so far (single vCPU boards) */
static uint64_t mark_addr;   /* 0: no mark */
static int have_mark;
static FILE *out;
static unsigned long marks_seen;            /* executions of the mark so far */
static unsigned long prof_from, prof_to;    /* profile between these marks (0: off) */
static int profiling;

/* One translated block, for the profile (a block may be translated again:
   the lines are summed per address afterwards). */
struct tb_prof {
    uint64_t vaddr;
    uint64_t n;     /* instructions in the block */
    uint64_t execs; /* executions inside the profiled window */
    struct tb_prof *next;
};
static struct tb_prof *tbs;

static void on_mark(unsigned int vcpu_index, void *userdata)
{
    (void)vcpu_index;
    (void)userdata;
    fprintf(out, "mark %llu\n", (unsigned long long)insns);
    ++marks_seen;
    profiling = prof_to != 0 && marks_seen >= prof_from && marks_seen < prof_to;
}

static void on_tb_exec(unsigned int vcpu_index, void *userdata)
{
    (void)vcpu_index;
    if (profiling) {
        ((struct tb_prof *)userdata)->execs++;
    }
}

static void on_tb(qemu_plugin_id_t id, struct qemu_plugin_tb *tb)
{
    size_t n = qemu_plugin_tb_n_insns(tb), i;
    (void)id;
    qemu_plugin_register_vcpu_tb_exec_inline(tb, QEMU_PLUGIN_INLINE_ADD_U64, &insns, n);
    if (prof_to != 0) {
        struct tb_prof *p = calloc(1, sizeof *p);
        if (p != NULL) {
            p->vaddr = qemu_plugin_tb_vaddr(tb);
            p->n = n;
            p->next = tbs;
            tbs = p;
            qemu_plugin_register_vcpu_tb_exec_cb(tb, on_tb_exec, QEMU_PLUGIN_CB_NO_REGS, p);
        }
    }
    if (have_mark) {
        for (i = 0; i < n; ++i) {
            struct qemu_plugin_insn *insn = qemu_plugin_tb_get_insn(tb, i);
            if (qemu_plugin_insn_vaddr(insn) == mark_addr) {
                qemu_plugin_register_vcpu_insn_exec_cb(insn, on_mark, QEMU_PLUGIN_CB_NO_REGS,
                                                       NULL);
            }
        }
    }
}

static void at_exit_cb(qemu_plugin_id_t id, void *userdata)
{
    (void)id;
    (void)userdata;
    const struct tb_prof *p;
    fprintf(out, "total %llu\n", (unsigned long long)insns);
    for (p = tbs; p != NULL; p = p->next) {
        if (p->execs != 0) {
            fprintf(out, "tb %llx %llu\n", (unsigned long long)p->vaddr,
                    (unsigned long long)(p->n * p->execs));
        }
    }
    fflush(out);
}

int qemu_plugin_install(qemu_plugin_id_t id, const qemu_info_t *info, int argc, char **argv)
{
    const char *path = NULL;
    int i;
    (void)info;
    for (i = 0; i < argc; ++i) {
        if (strncmp(argv[i], "out=", 4) == 0) {
            path = argv[i] + 4;
        } else if (strncmp(argv[i], "mark=", 5) == 0) {
            mark_addr = strtoull(argv[i] + 5, NULL, 16) & ~(uint64_t)1;
            have_mark = 1;
        } else if (strncmp(argv[i], "profile=", 8) == 0 &&
                   sscanf(argv[i] + 8, "%lu-%lu", &prof_from, &prof_to) == 2 &&
                   prof_from >= 1 && prof_to > prof_from) {
            /* window from the prof_from-th to the prof_to-th mark */
        } else {
            fprintf(stderr, "icount: bad argument '%s' (out=FILE, mark=HEXADDR, profile=I-J)\n",
                    argv[i]);
            return 1;
        }
    }
    if (path == NULL) {
        fprintf(stderr, "icount: out=FILE is required\n");
        return 1;
    }
    out = fopen(path, "w");
    if (out == NULL) {
        fprintf(stderr, "icount: cannot write %s\n", path);
        return 1;
    }
    setvbuf(out, NULL, _IOLBF, 0);
    qemu_plugin_register_vcpu_tb_trans_cb(id, on_tb);
    qemu_plugin_register_atexit_cb(id, at_exit_cb, NULL);
    return 0;
}
