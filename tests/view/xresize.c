/* Test helper (not a test): waits until a top-level X window whose title
 * starts with PREFIX appears (prt view sets "prt view | ..." once frames are
 * running), then resizes it to W x H, as a user dragging its border would.
 * Under Xvfb there is no window manager, so the request applies directly.
 * usage: xresize PREFIX W H [TIMEOUT_S]; exit 0 once resized, 1 on timeout. */
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <X11/Xlib.h>
#include <X11/Xutil.h>

static Window find(Display *d, Window w, const char *prefix)
{
    char *name = NULL;
    if (XFetchName(d, w, &name) && name) {
        bool match = strncmp(name, prefix, strlen(prefix)) == 0;
        XFree(name);
        if (match)
            return w;
    }
    Window root, parent, *kids = NULL;
    unsigned n = 0;
    Window found = 0;
    if (XQueryTree(d, w, &root, &parent, &kids, &n)) {
        for (unsigned i = 0; i < n && !found; i++)
            found = find(d, kids[i], prefix);
        if (kids)
            XFree(kids);
    }
    return found;
}

int main(int argc, char **argv)
{
    if (argc < 4) {
        fprintf(stderr, "usage: xresize PREFIX W H [TIMEOUT_S]\n");
        return 2;
    }
    unsigned width = (unsigned)atoi(argv[2]), height = (unsigned)atoi(argv[3]);
    double timeout = argc > 4 ? atof(argv[4]) : 60;
    Display *d = XOpenDisplay(NULL);
    if (!d) {
        fprintf(stderr, "xresize: cannot open the display\n");
        return 1;
    }
    struct timespec nap = {0, 10 * 1000 * 1000};
    for (double t = 0; t < timeout; t += 0.01) {
        Window w = find(d, DefaultRootWindow(d), argv[1]);
        if (w) {
            XResizeWindow(d, w, width, height);
            XSync(d, False);
            XCloseDisplay(d);
            return 0;
        }
        nanosleep(&nap, NULL);
    }
    fprintf(stderr, "xresize: no window titled '%s...' within %g s\n", argv[1], timeout);
    XCloseDisplay(d);
    return 1;
}
