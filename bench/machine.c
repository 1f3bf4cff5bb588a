/* The machine, the toolchain and the library the numbers come from (printed before the rows). */
#include "bench.h"

#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#ifndef QB_BENCH_COMPILER
#define QB_BENCH_COMPILER "unknown"
#endif
#ifndef QB_BENCH_FLAGS
#define QB_BENCH_FLAGS ""
#endif
#ifndef QB_BENCH_BUILDTYPE
#define QB_BENCH_BUILDTYPE ""
#endif

static long read_cache_sysfs(int level, const char *type)
{
    char path[128], buf[64];
    for (int i = 0; i < 8; i++) {
        snprintf(path, sizeof path, "/sys/devices/system/cpu/cpu0/cache/index%d/level", i);
        FILE *f = fopen(path, "r");
        if (!f) break;
        int lv = 0;
        if (fscanf(f, "%d", &lv) != 1) lv = 0;
        fclose(f);
        if (lv != level) continue;
        snprintf(path, sizeof path, "/sys/devices/system/cpu/cpu0/cache/index%d/type", i);
        f = fopen(path, "r");
        if (!f) continue;
        if (!fgets(buf, sizeof buf, f)) buf[0] = 0;
        fclose(f);
        if (strncmp(buf, type, strlen(type)) && strncmp(buf, "Unified", 7)) continue;
        snprintf(path, sizeof path, "/sys/devices/system/cpu/cpu0/cache/index%d/size", i);
        f = fopen(path, "r");
        if (!f) continue;
        long v = 0;
        char unit = 0;
        if (fscanf(f, "%ld%c", &v, &unit) < 1) v = 0;
        fclose(f);
        if (unit == 'K') v *= 1024;
        else if (unit == 'M') v *= 1024 * 1024;
        return v;
    }
    return 0;
}

static long cache_size(int level)
{
    long v = 0;
#ifdef _SC_LEVEL1_DCACHE_SIZE
    if (level == 1) v = sysconf(_SC_LEVEL1_DCACHE_SIZE);
    if (level == 2) v = sysconf(_SC_LEVEL2_CACHE_SIZE);
    if (level == 3) v = sysconf(_SC_LEVEL3_CACHE_SIZE);
#endif
    if (v <= 0) v = read_cache_sysfs(level, "Data");
    return v > 0 ? v : 0;
}

long long machine_mem_available(void)
{
    FILE *f = fopen("/proc/meminfo", "r");
    char line[256];
    long long kb = -1;
    if (f) {
        while (fgets(line, sizeof line, f))
            if (sscanf(line, "MemAvailable: %lld kB", &kb) == 1) break;
        fclose(f);
    }
    if (kb > 0) return kb * 1024;
    long pages = sysconf(_SC_AVPHYS_PAGES), ps = sysconf(_SC_PAGESIZE);
    return pages > 0 && ps > 0 ? (long long)pages * ps : (long long)1 << 30;
}

static void isa_list(char *buf, size_t len)
{
    buf[0] = 0;
#if defined(__x86_64__) || defined(__i386__)
    __builtin_cpu_init();
    struct { const char *name; int on; } f[] = {
        {"sse4.1", __builtin_cpu_supports("sse4.1")}, {"sse4.2", __builtin_cpu_supports("sse4.2")},
        {"avx", __builtin_cpu_supports("avx")}, {"avx2", __builtin_cpu_supports("avx2")},
        {"fma", __builtin_cpu_supports("fma")}, {"avx512f", __builtin_cpu_supports("avx512f")},
        {"avx512vl", __builtin_cpu_supports("avx512vl")}, {"avx512dq", __builtin_cpu_supports("avx512dq")},
        {"avx512bw", __builtin_cpu_supports("avx512bw")},
    };
    for (size_t i = 0; i < sizeof f / sizeof f[0]; i++)
        if (f[i].on) {
            if (buf[0]) strncat(buf, " ", len - strlen(buf) - 1);
            strncat(buf, f[i].name, len - strlen(buf) - 1);
        }
#else
    snprintf(buf, len, "(not x86)");
#endif
    if (!buf[0]) snprintf(buf, len, "none of sse4.1/avx2/avx512");
}

const char *backend_unavailable_reason(qb_backend b)
{
    static char why[320];
    if (qb_backend_available(b)) return NULL;
#if defined(__x86_64__) || defined(__i386__)
    __builtin_cpu_init();
    int cpu = 1;
    const char *need = "";
    if (b == QB_BACKEND_SSE41) cpu = __builtin_cpu_supports("sse4.1"), need = "SSE4.1";
    if (b == QB_BACKEND_AVX2) cpu = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma"), need = "AVX2 and FMA";
    if (b == QB_BACKEND_AVX512)
        cpu = __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl") &&
              __builtin_cpu_supports("avx512dq") && __builtin_cpu_supports("avx512bw"),
        need = "AVX-512 F/VL/DQ/BW";
    if (!cpu) {
        snprintf(why, sizeof why, "this CPU has no %s", need);
        return why;
    }
#endif
    if (b == QB_BACKEND_OPENCL) {
        snprintf(why, sizeof why, "%s",
                 qb_opencl_device_count() == 0 ? "no OpenCL device (or the OpenCL backend is not built into this library yet)"
                                               : "the OpenCL backend is not built into this library");
        return why;
    }
    /* let the library say why */
    qb_options o = {0};
    o.backend = b;
    qb_context *c = NULL;
    if (qb_context_create(&o, &c) == QB_OK) {
        qb_context_destroy(c);
        snprintf(why, sizeof why, "not available");
    } else {
        const char *e = qb_last_error_global();
        snprintf(why, sizeof why, "%s", e && *e ? e : "not built into this library (-Dsimd=disabled?)");
    }
    return why;
}

void machine_probe(bench_machine *m)
{
    memset(m, 0, sizeof *m);
    FILE *f = fopen("/proc/cpuinfo", "r");
    char line[512];
    snprintf(m->cpu_model, sizeof m->cpu_model, "unknown CPU");
    if (f) {
        while (fgets(line, sizeof line, f))
            if (!strncmp(line, "model name", 10)) {
                char *p = strchr(line, ':');
                if (p) {
                    p++;
                    while (*p == ' ') p++;
                    p[strcspn(p, "\n")] = 0;
                    snprintf(m->cpu_model, sizeof m->cpu_model, "%s", p);
                }
                break;
            }
        fclose(f);
    }
    isa_list(m->isa, sizeof m->isa);
    m->cores_online = (int)sysconf(_SC_NPROCESSORS_ONLN);
    if (m->cores_online < 1) m->cores_online = 1;
    m->l1d = cache_size(1), m->l2 = cache_size(2), m->l3 = cache_size(3);
    if (!m->l1d) m->l1d = 32 * 1024;
    if (!m->l2) m->l2 = 1024 * 1024;
    /* A last level that one core can really use is at most ~100 MiB on current parts (the
     * biggest per-CCD L3s are 96 MiB). Larger figures come from VMs reporting the host's
     * total; sizes then assume 100 MiB, so that the "DRAM" size surely misses the cache. */
    const long l3cap = 100L * 1024 * 1024;
    if (!m->l3) {
        m->l3_effective = 8 * m->l2 > l3cap ? l3cap : 8 * m->l2;
        snprintf(m->l3_note, sizeof m->l3_note, "no L3 reported: L3 sizes assume %ld MiB", m->l3_effective >> 20);
    } else if (m->l3 > l3cap) {
        m->l3_effective = l3cap;
        snprintf(m->l3_note, sizeof m->l3_note,
                 "L3 reported as %ld MiB (a VM's or a whole package's figure): sizes assume %ld MiB usable",
                 m->l3 >> 20, l3cap >> 20);
    } else {
        m->l3_effective = m->l3;
    }
    m->mem_available = machine_mem_available();
    snprintf(m->compiler, sizeof m->compiler, "%s", QB_BENCH_COMPILER);
    snprintf(m->flags, sizeof m->flags, "%s", QB_BENCH_FLAGS);
    snprintf(m->build_type, sizeof m->build_type, "%s", QB_BENCH_BUILDTYPE);
    snprintf(m->library, sizeof m->library, "qbatch %s (headers %d.%d.%d)", qb_version_string(), QB_VERSION_MAJOR,
             QB_VERSION_MINOR, QB_VERSION_PATCH);
    m->backends_built[0] = 0;
    for (int b = QB_BACKEND_SCALAR; b < QB_BACKEND_COUNT; b++) {
        char part[48];
        snprintf(part, sizeof part, "%s%s%s", m->backends_built[0] ? " " : "", qb_backend_name((qb_backend)b),
                 qb_backend_available((qb_backend)b) ? "" : "(-)");
        strncat(m->backends_built, part, sizeof m->backends_built - strlen(m->backends_built) - 1);
    }
    int nd = qb_opencl_device_count();
    if (nd <= 0) snprintf(m->opencl, sizeof m->opencl, "no OpenCL device (backend not built yet): OpenCL rows are absent");
    else {
        qb_opencl_device_desc d;
        if (qb_opencl_device_info(0, &d) == QB_OK)
            snprintf(m->opencl, sizeof m->opencl, "%d device(s); first: %s (%s, %s, %d CUs)", nd, d.device_name,
                     d.platform_name, d.device_type, d.compute_units);
        else snprintf(m->opencl, sizeof m->opencl, "%d device(s)", nd);
    }
    snprintf(m->peers, sizeof m->peers, "%s", bench_peer_names());
    time_t now = time(NULL);
    struct tm tm;
    gmtime_r(&now, &tm);
    strftime(m->date, sizeof m->date, "%Y-%m-%dT%H:%M:%SZ", &tm);
    if (gethostname(m->host, sizeof m->host)) snprintf(m->host, sizeof m->host, "unknown");
    m->host[sizeof m->host - 1] = 0;
}

static void human(long bytes, char *buf, size_t len)
{
    if (bytes >= 1L << 20) snprintf(buf, len, "%ld MiB", bytes >> 20);
    else snprintf(buf, len, "%ld KiB", bytes >> 10);
}

void machine_print(FILE *f, const bench_machine *m)
{
    char a[32], b[32], c[32];
    human(m->l1d, a, sizeof a), human(m->l2, b, sizeof b), human(m->l3, c, sizeof c);
    fprintf(f, "machine   %s, %d cores online, ISA: %s\n", m->cpu_model, m->cores_online, m->isa);
    fprintf(f, "caches    L1d %s, L2 %s, L3 %s per cpu0 (OS report)%s%s\n", a, b, m->l3 ? c : "none",
            m->l3_note[0] ? "; " : "", m->l3_note);
    fprintf(f, "memory    %.1f GiB available\n", (double)m->mem_available / (1 << 30));
    fprintf(f, "compiler  %s, %s build, flags: %s\n", m->compiler, m->build_type, m->flags);
    fprintf(f, "library   %s; backends (-: not available here): %s\n", m->library, m->backends_built);
    fprintf(f, "opencl    %s\n", m->opencl);
    fprintf(f, "peers     %s\n", m->peers[0] ? m->peers : "none built (-Dpeers=auto finds cglm and Eigen)");
    fprintf(f, "pinning   %s\n", m->pinning);
    fprintf(f, "date      %s on %s\n", m->date, m->host);
}
