/* Small helpers shared by the subcommands and benchmarks (app_util.h). */
#include "app/app_util.h"

#include <stdio.h>
#include <string.h>
#include <strings.h>

#include "bake/bake.h"

void prt_json_string(const char *s)
{
    putchar('"');
    for (const unsigned char *p = (const unsigned char *)s; *p; p++) {
        if (*p == '"' || *p == '\\')
            printf("\\%c", *p);
        else if (*p < 0x20)
            printf("\\u%04x", *p);
        else
            putchar(*p);
    }
    putchar('"');
}

bool prt_has_suffix(const char *s, const char *suffix)
{
    size_t n = strlen(s), k = strlen(suffix);
    return n >= k && strcmp(s + n - k, suffix) == 0;
}

bool prt_has_suffix_nocase(const char *s, const char *suffix)
{
    size_t n = strlen(s), k = strlen(suffix);
    return n >= k && strcasecmp(s + n - k, suffix) == 0;
}

const prt_transfer *prt_most_complete_transfer(const prt_file *f)
{
    static const prt_policy prefer[] = {PRT_POLICY_GLOSSY_INTERREFLECTED, PRT_POLICY_INTERREFLECTED,
                                        PRT_POLICY_SHADOWED, PRT_POLICY_UNSHADOWED};
    const prt_transfer *t = NULL;
    for (int i = 0; i < 4 && !t; i++)
        t = prt_file_find(f, prefer[i]);
    return t;
}

bool prt_parse_policies(const char *text, uint32_t *bits, char *bad, size_t n)
{
    *bits = 0;
    if (strcmp(text, "all") == 0) {
        *bits = PRT_BAKE_POLICY_MASK;
        return true;
    }
    char buf[256];
    snprintf(buf, sizeof buf, "%s", text);
    char *save = NULL;
    for (char *tok = strtok_r(buf, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
        int p = prt_policy_parse(tok);
        if (p < 0) {
            snprintf(bad, n, "%s", tok);
            return false;
        }
        *bits |= PRT_BAKE_POLICY_BIT(p);
    }
    if (!*bits) {
        snprintf(bad, n, "%s", text);
        return false;
    }
    return true;
}

void prt_progress_bar_text(double fraction, char bar[PRT_BAR_WIDTH + 1])
{
    int fill = (int)(fraction * PRT_BAR_WIDTH + 0.5);
    for (int i = 0; i < PRT_BAR_WIDTH; i++)
        bar[i] = i < fill ? '#' : '.';
    bar[PRT_BAR_WIDTH] = 0;
}
