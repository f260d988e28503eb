#include "core/fileio.h"

#include <errno.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

bool prt_read_file(const char *path, unsigned char **data, size_t *size, prt_error *err)
{
    *data = NULL;
    *size = 0;
    FILE *f = fopen(path, "rb");
    if (!f)
        return prt_fail(err, "%s: cannot open: %s", path, strerror(errno));
    struct stat st;
    if (fstat(fileno(f), &st) != 0 || !S_ISREG(st.st_mode)) {
        fclose(f);
        return prt_fail(err, "%s: not a regular file", path);
    }
    size_t n = (size_t)st.st_size;
    unsigned char *buf = malloc(n + 1);
    if (!buf) {
        fclose(f);
        return prt_fail(err, "%s: out of memory reading %zu bytes", path, n);
    }
    size_t got = fread(buf, 1, n, f);
    int read_error = ferror(f);
    fclose(f);
    if (got != n || read_error) {
        free(buf);
        return prt_fail(err, "%s: read error", path);
    }
    buf[n] = 0;
    *data = buf;
    *size = n;
    return true;
}

bool prt_temp_path(const char *path, char *tmp, size_t n, prt_error *err)
{
    static atomic_uint counter;
    const char *slash = strrchr(path, '/');
    const char *name = slash ? slash + 1 : path;
    size_t dir_len = (size_t)(name - path);
    const char *dot = strrchr(name, '.');
    const char *ext = (dot && dot != name) ? dot : "";
    int len = snprintf(tmp, n, "%.*s.%.*s.tmp%ld-%u%s", (int)dir_len, path,
                       (int)(strlen(name) - strlen(ext)), name, (long)getpid(),
                       atomic_fetch_add(&counter, 1u), ext);
    if (len < 0 || (size_t)len >= n)
        return prt_fail(err, "%s: path too long", path);
    return true;
}

bool prt_commit_temp(const char *tmp, const char *path, prt_error *err)
{
    if (rename(tmp, path) != 0) {
        int e = errno;
        remove(tmp);
        return prt_fail(err, "%s: cannot replace file: %s", path, strerror(e));
    }
    return true;
}

bool prt_write_file_atomic(const char *path, const void *data, size_t size, prt_error *err)
{
    char tmp[4096];
    if (!prt_temp_path(path, tmp, sizeof tmp, err))
        return false;
    FILE *f = fopen(tmp, "wb");
    if (!f)
        return prt_fail(err, "%s: cannot create: %s", path, strerror(errno));
    bool ok = fwrite(data, 1, size, f) == size;
    ok = (fflush(f) == 0) && ok;
    ok = (fclose(f) == 0) && ok;
    if (!ok) {
        remove(tmp);
        return prt_fail(err, "%s: write failed (disk full?)", path);
    }
    return prt_commit_temp(tmp, path, err);
}

bool prt_file_exists(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0 && S_ISREG(st.st_mode);
}
