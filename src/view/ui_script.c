/* Scripted panel input (ui_script.h). */
#include "view/ui_script.h"

#include <float.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

static bool parse_action(const char *p, size_t len, const char *text, prt_ui_action *a, prt_error *err)
{
    memset(a, 0, sizeof *a);
    if (len == 4 && strncasecmp(p, "wait", 4) == 0) {
        a->kind = PRT_UI_WAIT;
        return true;
    }
    const char *name;
    size_t name_len;
    if (len > 6 && strncasecmp(p, "click:", 6) == 0) {
        a->kind = PRT_UI_CLICK;
        name = p + 6;
        name_len = len - 6;
    } else if (len > 4 && strncasecmp(p, "set:", 4) == 0) {
        a->kind = PRT_UI_SET;
        name = p + 4;
        const char *eq = memchr(name, '=', len - 4);
        if (!eq || eq == name || eq == p + len - 1)
            return prt_fail(err, "--ui-script: '%.*s' in '%s': expected set:NAME=VALUE", (int)len, p, text);
        name_len = (size_t)(eq - name);
        char num[64];
        size_t n = (size_t)(p + len - (eq + 1));
        if (n >= sizeof num)
            return prt_fail(err, "--ui-script: '%.*s': value too long", (int)len, p);
        memcpy(num, eq + 1, n);
        num[n] = '\0';
        char *end;
        a->value = strtod(num, &end);
        if (*end || end == num)
            return prt_fail(err, "--ui-script: '%.*s' in '%s': '%s' is not a number", (int)len, p, text, num);
    } else {
        return prt_fail(err, "--ui-script: unknown action '%.*s' in '%s' (click:NAME, set:NAME=VALUE, wait)",
                        (int)len, p, text);
    }
    if (name_len == 0 || name_len >= sizeof a->name)
        return prt_fail(err, "--ui-script: '%.*s': the widget name must be 1 to %d characters", (int)len, p,
                        (int)sizeof a->name - 1);
    memcpy(a->name, name, name_len);
    a->name[name_len] = '\0';
    return true;
}

bool prt_ui_script_parse(const char *text, prt_ui_script *s, prt_error *err)
{
    memset(s, 0, sizeof *s);
    const char *p = text;
    while (*p) {
        const char *end = strchr(p, ',');
        size_t len = end ? (size_t)(end - p) : strlen(p);
        if (s->count >= PRT_UI_SCRIPT_MAX)
            return prt_fail(err, "--ui-script: more than %d actions", PRT_UI_SCRIPT_MAX);
        if (!parse_action(p, len, text, &s->actions[s->count], err))
            return false;
        s->count++;
        if (!end)
            break;
        p = end + 1;
    }
    if (s->count == 0)
        return prt_fail(err, "--ui-script: no actions");
    return true;
}

int prt_ui_script_frames(const prt_ui_script *s)
{
    int n = 0;
    for (int i = 0; i < s->count; i++)
        n += s->actions[i].kind == PRT_UI_WAIT ? 1 : 3;
    return n;
}

bool prt_ui_script_done(const prt_ui_script *s)
{
    return s->current >= s->count;
}

bool prt_ui_script_step(prt_ui_script *s, prt_ui *ui, prt_error *err)
{
    if (prt_ui_script_done(s)) {
        prt_ui_script_mouse(ui, -FLT_MAX, -FLT_MAX, false); /* away: the real pointer stays out */
        return true;
    }
    const prt_ui_action *a = &s->actions[s->current];
    if (a->kind == PRT_UI_WAIT) {
        prt_ui_script_mouse(ui, -FLT_MAX, -FLT_MAX, false);
        s->current++;
        return true;
    }
    switch (s->phase) {
    case 0: /* find it (laid out last frame) and hover */
        if (!prt_ui_target(ui, a->name, a->kind == PRT_UI_SET, a->value, &s->x, &s->y)) {
            if (++s->waited > PRT_UI_SCRIPT_PATIENCE)
                return prt_fail(err, "view: --ui-script: no widget '%s' on the panel after %d frames (is the panel "
                                     "shown: --ui, or TAB in --keys?)",
                                a->name, PRT_UI_SCRIPT_PATIENCE);
            prt_ui_script_mouse(ui, -FLT_MAX, -FLT_MAX, false);
            return true;
        }
        prt_ui_script_mouse(ui, s->x, s->y, false);
        s->phase = 1;
        return true;
    case 1: /* press */
        prt_ui_script_mouse(ui, s->x, s->y, true);
        s->phase = 2;
        return true;
    default: /* release: the click is complete */
        prt_ui_script_mouse(ui, s->x, s->y, false);
        s->phase = 0;
        s->waited = 0;
        s->current++;
        return true;
    }
}
