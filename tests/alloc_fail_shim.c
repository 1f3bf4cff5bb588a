/*
 * alloc_fail_shim: an LD_PRELOAD library that makes the k-th heap allocation of one object
 * (libqbatch, or the main program) fail, and counts that object's live allocations, so that
 * a test can walk k = 1, 2, ... through a call until it succeeds and check that every failure
 * was clean and nothing leaked. Only calls made from that object's own code count: the return
 * address of malloc, calloc, realloc, aligned_alloc and posix_memalign is compared with the
 * object's executable segments, found once (dl_iterate_phdr) when the shim is armed, so
 * libc's, OpenMP's, the OpenCL ICD's and assimp's allocations go through untouched.
 *
 * Armed from a test (qbt_alloc_arm(object, k), qbt_alloc_disarm(), qbt_alloc_live(),
 * qbt_alloc_reached(), looked up with dlsym) or from the environment at load time:
 * QBT_ALLOC_FAIL=k, QBT_ALLOC_FROM=libqbatch|exe; then, at exit, a line on standard error
 * says whether the k-th allocation was reached and how many of the object's allocations
 * were still live (tests/alloc_fail_test.sh reads it).
 */
#ifndef _GNU_SOURCE
#define _GNU_SOURCE
#endif
#include <dlfcn.h>
#include <errno.h>
#include <link.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define SEGS 8
static uintptr_t seg_lo[SEGS], seg_hi[SEGS];
static int n_segs;
static atomic_long countdown; /* > 0: the allocation that brings it to 0 fails */
static atomic_int armed, reached;

/* the object's live allocations, by address (open addressing; 0 empty, 1 deleted) */
#define SLOTS (1u << 16)
static uintptr_t live_tab[SLOTS];
static long live_n;
static pthread_mutex_t live_mu = PTHREAD_MUTEX_INITIALIZER;

static void *(*real_malloc)(size_t);
static void *(*real_calloc)(size_t, size_t);
static void *(*real_realloc)(void *, size_t);
static void (*real_free)(void *);
static void *(*real_aligned_alloc)(size_t, size_t);
static int (*real_posix_memalign)(void **, size_t, size_t);

/* dlsym(RTLD_NEXT) may itself call calloc: a small static arena serves it meanwhile */
static char boot[4096];
static size_t boot_used;
static int resolving;

static void resolve(void)
{
    if (real_malloc || resolving) return;
    resolving = 1;
    real_calloc = (void *(*)(size_t, size_t))dlsym(RTLD_NEXT, "calloc");
    real_malloc = (void *(*)(size_t))dlsym(RTLD_NEXT, "malloc");
    real_realloc = (void *(*)(void *, size_t))dlsym(RTLD_NEXT, "realloc");
    real_free = (void (*)(void *))dlsym(RTLD_NEXT, "free");
    real_aligned_alloc = (void *(*)(size_t, size_t))dlsym(RTLD_NEXT, "aligned_alloc");
    real_posix_memalign = (int (*)(void **, size_t, size_t))dlsym(RTLD_NEXT, "posix_memalign");
    resolving = 0;
}

static int from_object(const void *ret)
{
    const uintptr_t a = (uintptr_t)ret;
    for (int k = 0; k < n_segs; k++)
        if (a >= seg_lo[k] && a < seg_hi[k]) return 1;
    return 0;
}

/* the object's allocation: 1 when it must fail */
static int should_fail(const void *ret)
{
    if (!atomic_load(&armed) || !from_object(ret)) return 0;
    if (atomic_fetch_sub(&countdown, 1) == 1) {
        atomic_store(&reached, 1);
        return 1;
    }
    return 0;
}

static size_t slot_of(uintptr_t p) { return (size_t)((p >> 4) * 0x9E3779B97F4A7C15ull >> 48) & (SLOTS - 1); }

static void track(const void *ret, void *p)
{
    if (!p || !atomic_load(&armed) || !from_object(ret)) return;
    pthread_mutex_lock(&live_mu);
    for (size_t i = slot_of((uintptr_t)p), n = 0; n < SLOTS; i = (i + 1) & (SLOTS - 1), n++)
        if (live_tab[i] <= 1) {
            live_tab[i] = (uintptr_t)p, live_n++;
            break;
        }
    pthread_mutex_unlock(&live_mu);
}

static void untrack(void *p)
{
    if (!p || !live_n) return;
    pthread_mutex_lock(&live_mu);
    for (size_t i = slot_of((uintptr_t)p), n = 0; n < SLOTS && live_tab[i]; i = (i + 1) & (SLOTS - 1), n++)
        if (live_tab[i] == (uintptr_t)p) {
            live_tab[i] = 1, live_n--;
            break;
        }
    pthread_mutex_unlock(&live_mu);
}

static int find_segments(struct dl_phdr_info *info, size_t size, void *arg)
{
    (void)size;
    const char *want = arg;
    const int exe = !strcmp(want, "exe");
    if (exe ? info->dlpi_name[0] != 0 : !strstr(info->dlpi_name, want)) return 0;
    for (int k = 0; k < info->dlpi_phnum && n_segs < SEGS; k++) {
        const ElfW(Phdr) *ph = &info->dlpi_phdr[k];
        if (ph->p_type == PT_LOAD && (ph->p_flags & PF_X)) {
            seg_lo[n_segs] = info->dlpi_addr + ph->p_vaddr;
            seg_hi[n_segs] = seg_lo[n_segs] + ph->p_memsz;
            n_segs++;
        }
    }
    return 1; /* the first match */
}

/* fail the k-th allocation of `object` ("libqbatch" or "exe") from now on; 0 if not found */
int qbt_alloc_arm(const char *object, long k)
{
    resolve();
    n_segs = 0;
    dl_iterate_phdr(find_segments, (void *)object);
    atomic_store(&countdown, k), atomic_store(&reached, 0);
    atomic_store(&armed, n_segs > 0);
    return n_segs > 0;
}

void qbt_alloc_disarm(void) { atomic_store(&armed, 0); }
long qbt_alloc_live(void) { return live_n; }
int qbt_alloc_reached(void) { return atomic_load(&reached); }

static long env_k;
__attribute__((constructor)) static void from_env(void)
{
    const char *k = getenv("QBT_ALLOC_FAIL"), *from = getenv("QBT_ALLOC_FROM");
    if (!k) return;
    env_k = atol(k);
    if (env_k > 0 && !qbt_alloc_arm(from ? from : "exe", env_k))
        fprintf(stderr, "alloc_fail_shim: no object named %s\n", from ? from : "exe");
}

__attribute__((destructor)) static void report(void)
{
    if (env_k > 0) fprintf(stderr, "alloc_fail_shim: k=%ld reached=%d live=%ld\n", env_k, qbt_alloc_reached(), live_n);
}

void *malloc(size_t n)
{
    resolve();
    if (!real_malloc) { /* during dlsym: the boot arena */
        void *p = boot + boot_used;
        boot_used += (n + 15) & ~(size_t)15;
        return boot_used <= sizeof boot ? p : NULL;
    }
    const void *ret = __builtin_return_address(0);
    if (should_fail(ret)) {
        errno = ENOMEM;
        return NULL;
    }
    void *p = real_malloc(n);
    track(ret, p);
    return p;
}

void *calloc(size_t a, size_t b)
{
    resolve();
    if (!real_calloc) {
        size_t n = a * b;
        void *p = boot + boot_used;
        boot_used += (n + 15) & ~(size_t)15;
        if (boot_used > sizeof boot) return NULL;
        memset(p, 0, n);
        return p;
    }
    const void *ret = __builtin_return_address(0);
    if (should_fail(ret)) {
        errno = ENOMEM;
        return NULL;
    }
    void *p = real_calloc(a, b);
    track(ret, p);
    return p;
}

void *realloc(void *q, size_t n)
{
    resolve();
    const void *ret = __builtin_return_address(0);
    if (should_fail(ret)) {
        errno = ENOMEM;
        return NULL;
    }
    void *p = real_realloc(q, n);
    if (p) {
        untrack(q);
        track(ret, p);
    }
    return p;
}

void free(void *p)
{
    if ((char *)p >= boot && (char *)p < boot + sizeof boot) return;
    resolve();
    untrack(p);
    real_free(p);
}

void *aligned_alloc(size_t al, size_t n)
{
    resolve();
    const void *ret = __builtin_return_address(0);
    if (should_fail(ret)) {
        errno = ENOMEM;
        return NULL;
    }
    void *p = real_aligned_alloc(al, n);
    track(ret, p);
    return p;
}

int posix_memalign(void **out, size_t al, size_t n)
{
    resolve();
    const void *ret = __builtin_return_address(0);
    if (should_fail(ret)) return ENOMEM;
    int e = real_posix_memalign(out, al, n);
    if (!e) track(ret, *out);
    return e;
}
