/* script.h -- the event scripts umbra view replays (--script FILE; read
 * by script.c, played by view.c): one command a line, drag|pan|light X0 Y0
 * X1 Y1 STEPS [MS], handle FACE DX DY STEPS [MS] (a left drag from the
 * crop box's handle of FACE, 0..5 = x0 x1 y0 y1 z0 z1, by DX DY pixels),
 * click X Y (a left click), wheel N, key K, wait MS, refine [MS],
 * screenshot OUT.png, mark TEXT, tf2d-add rect|triangle X Y (a widget at
 * window pixel X Y of the 2D-TF panel, as key a or A with the pointer
 * there), tf2d-delete (the selected widget, as key Delete), quit; #
 * starts a comment. */
#ifndef UM_VIEWER_SCRIPT_H
#define UM_VIEWER_SCRIPT_H

typedef enum {
    UM_SCRIPT_WAIT, UM_SCRIPT_DRAG, UM_SCRIPT_PAN, UM_SCRIPT_LIGHT, UM_SCRIPT_WHEEL, UM_SCRIPT_KEY,
    UM_SCRIPT_REFINE, UM_SCRIPT_SHOT, UM_SCRIPT_MARK, UM_SCRIPT_QUIT, UM_SCRIPT_HANDLE,
    UM_SCRIPT_CLICK, UM_SCRIPT_TF2D_ADD, UM_SCRIPT_TF2D_DELETE
} um_viewer_script_op;

typedef struct {
    um_viewer_script_op op;
    double a[6];                /* tf2d-add: a[0] the umbra_tf2d_type, a[1..2] X Y */
    char *s;
    int line;
} um_viewer_script_cmd;

typedef struct {
    const char *file;
    um_viewer_script_cmd *cmd;
    int n;
    int pc, sub;                /* the command running and its step */
    double next;                /* seconds: when it continues */
    double deadline;            /* refine's timeout */
    int started;                /* the first frame has been shown */
    int failed;
} um_viewer_script;

/* Read the script at path into sc (its file name is kept, not copied); 0,
 * or 1 after printing the error (file and line). */
int um_viewer_script_load(um_viewer_script *sc, const char *path);
void um_viewer_script_free(um_viewer_script *sc);

#endif
