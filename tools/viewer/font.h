/* font.h -- the overlay text's glyphs (font.c). */
#ifndef UM_VIEWER_FONT_H
#define UM_VIEWER_FONT_H

/* 5x8 glyphs for ASCII 32..126, one byte per column, bit 0 the top row. */
extern const unsigned char um_viewer_font5x8[95][5];

#endif
