/* replay.c -- umbra view's --script playback (ui.h): each command
 * becomes the SDL events a user would make, pushed on the queue the
 * window's own events go through. */
#include "ui.h"
#include "cropbox.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static void push_button(um_viewer *v, int down, int button, int x, int y)
{
    SDL_Event e;
    memset(&e, 0, sizeof e);
    e.type = down ? SDL_MOUSEBUTTONDOWN : SDL_MOUSEBUTTONUP;
    e.button.windowID = SDL_GetWindowID(v->win);
    e.button.button = (Uint8)button;
    e.button.state = down ? SDL_PRESSED : SDL_RELEASED;
    e.button.clicks = 1;
    e.button.x = x;
    e.button.y = y;
    SDL_PushEvent(&e);
}

/* A pointer move with `button` held (0: none). */
static void push_motion(um_viewer *v, int x, int y, int button)
{
    SDL_Event e;
    memset(&e, 0, sizeof e);
    e.type = SDL_MOUSEMOTION;
    e.motion.windowID = SDL_GetWindowID(v->win);
    e.motion.state = button ? SDL_BUTTON(button) : 0;
    e.motion.x = x;
    e.motion.y = y;
    SDL_PushEvent(&e);
}

/* Run the script as far as it can go now (it never blocks the loop). */
void um_viewer_script_tick(um_viewer *v, double t)
{
    um_viewer_script *sc = &v->sc;
    if (!sc->started) {
        if (!v->shown) return;
        sc->started = 1;
        sc->next = t;
    }
    while (sc->pc < sc->n && t >= sc->next && !v->quitting) {
        um_viewer_script_cmd *c = &sc->cmd[sc->pc];
        switch (c->op) {
        case UM_SCRIPT_WAIT:
            if (sc->sub == 0) { sc->sub = 1; sc->next = t + c->a[0] / 1e3; continue; }
            break;
        case UM_SCRIPT_HANDLE: {
            /* Becomes the left drag from where the handle is now. */
            double h[6][2];
            if (!v->ro.have_crop || !v->ro.crop_index ||
                um_cropbox_project(v->vol, &v->ro, v->ro.crop, NULL, h)) {
                fprintf(stderr, "umbra view: %s:%d: handle: the crop box is off (key x turns it on)\n", sc->file,
                        c->line);
                sc->failed = 1;
                v->quitting = 1;
                return;
            }
            const int f = (int)c->a[0];
            const double x = floor(h[f][0]), y = floor(h[f][1]);
            const double drag[6] = {x, y, x + c->a[1], y + c->a[2], c->a[3], c->a[4]};
            memcpy(c->a, drag, sizeof drag);
            c->op = UM_SCRIPT_DRAG;
        }
        /* fall through */
        case UM_SCRIPT_DRAG: case UM_SCRIPT_PAN: case UM_SCRIPT_LIGHT: {
            int button = c->op == UM_SCRIPT_PAN ? SDL_BUTTON_RIGHT : SDL_BUTTON_LEFT, steps = (int)c->a[4];
            if (sc->sub == 0) {
                v->shift_script = c->op == UM_SCRIPT_LIGHT;
                push_button(v, 1, button, (int)c->a[0], (int)c->a[1]);
            } else {
                double u = (double)sc->sub / steps;
                push_motion(v, (int)lrint(c->a[0] + u * (c->a[2] - c->a[0])),
                            (int)lrint(c->a[1] + u * (c->a[3] - c->a[1])), button);
            }
            if (sc->sub < steps) { sc->sub++; sc->next = t + c->a[5] / 1e3; return; }
            push_button(v, 0, button, (int)c->a[2], (int)c->a[3]);
            break;
        }
        case UM_SCRIPT_CLICK:
            push_motion(v, (int)c->a[0], (int)c->a[1], 0);
            push_button(v, 1, SDL_BUTTON_LEFT, (int)c->a[0], (int)c->a[1]);
            push_button(v, 0, SDL_BUTTON_LEFT, (int)c->a[0], (int)c->a[1]);
            break;
        case UM_SCRIPT_TF2D_ADD: case UM_SCRIPT_TF2D_DELETE: {
            /* What the keys do (a or A with the pointer at X Y; Delete),
             * failing the script where a key would only say why. */
            const int bad = c->op == UM_SCRIPT_TF2D_ADD
                                ? um_viewer_tf2d_add(v, (umbra_tf2d_type)c->a[0], (int)c->a[1], (int)c->a[2])
                                : um_viewer_tf2d_delete(v);
            if (bad) {
                fprintf(stderr, "umbra view: %s:%d: %s: %s\n", sc->file, c->line,
                        c->op == UM_SCRIPT_TF2D_ADD ? "tf2d-add" : "tf2d-delete", v->message);
                sc->failed = 1;
                v->quitting = 1;
                return;
            }
            break;
        }
        case UM_SCRIPT_WHEEL: {
            SDL_Event e;
            memset(&e, 0, sizeof e);
            e.type = SDL_MOUSEWHEEL;
            e.wheel.windowID = SDL_GetWindowID(v->win);
            e.wheel.y = (Sint32)c->a[0];
            e.wheel.direction = SDL_MOUSEWHEEL_NORMAL;
            SDL_PushEvent(&e);
            break;
        }
        case UM_SCRIPT_KEY: {
            SDL_Event e;
            memset(&e, 0, sizeof e);
            e.type = SDL_KEYDOWN;
            e.key.windowID = SDL_GetWindowID(v->win);
            e.key.state = SDL_PRESSED;
            e.key.keysym.sym = SDL_GetKeyFromName(c->s);
            e.key.keysym.scancode = SDL_GetScancodeFromKey(e.key.keysym.sym);
            /* One upper-case letter is that key with shift (key T). */
            if (c->s[0] >= 'A' && c->s[0] <= 'Z' && c->s[1] == '\0') e.key.keysym.mod = KMOD_LSHIFT;
            SDL_PushEvent(&e);
            break;
        }
        case UM_SCRIPT_REFINE:
            if (sc->sub == 0) { sc->sub = 1; sc->deadline = t + c->a[0] / 1e3; }
            if (!(v->shown && v->shown->gen == v->gen && v->shown->level == UM_VIEWER_LEVEL_FULL && !v->moving &&
                  v->drag == UM_DRAG_NONE)) {
                if (t < sc->deadline) return;
                fprintf(stderr, "umbra view: %s:%d: no full-resolution frame within %g ms\n", sc->file, c->line,
                        c->a[0]);
                sc->failed = 1;
            }
            break;
        case UM_SCRIPT_SHOT:
            if (sc->sub == 0) {
                sc->sub = 1;
                free(v->shot_wait);
                v->shot_wait = strdup(c->s);
                um_viewer_screenshot(v, c->s);
                return;
            }
            if (v->shot_wait) return;
            break;
        case UM_SCRIPT_MARK:
            /* A label in the frame log (for benchmarks). */
            if (v->frame_log) {
                printf("{\"mark\":\"");
                for (const char *p = c->s; *p; p++)
                    if (*p != '"' && *p != '\\' && (unsigned char)*p >= 32) putchar(*p);
                printf("\",\"t_ms\":%.1f}\n", 1e3 * (t - v->t0));
                fflush(stdout);
            }
            break;
        case UM_SCRIPT_QUIT: {
            /* Through the queue, after the events pushed before it. */
            SDL_Event e;
            memset(&e, 0, sizeof e);
            e.type = SDL_QUIT;
            SDL_PushEvent(&e);
            break;
        }
        }
        sc->pc++;
        sc->sub = 0;
        if (c->op == UM_SCRIPT_DRAG || c->op == UM_SCRIPT_PAN || c->op == UM_SCRIPT_LIGHT) {
            sc->next = t + c->a[5] / 1e3;
            return;
        }
        /* Let the loop handle a pushed event before the next command (a
         * refine after a key must see the request the key makes). */
        if (c->op == UM_SCRIPT_KEY || c->op == UM_SCRIPT_WHEEL || c->op == UM_SCRIPT_CLICK) return;
    }
}
