/* font5x7.h -- the built-in 5 x 7 bitmap font the image annotations (the
 * orientation marker, the scalar bar) draw their letters and numbers with. */
#ifndef UMBRA_RENDER_FONT5X7_H
#define UMBRA_RENDER_FONT5X7_H

/* Character c's 7 rows, top to bottom, bit 4 the leftmost of 5 columns;
 * NULL when the font has no glyph for c. The font holds the digits,
 * A-Z, x y z and e in lower case, space and . - + _ */
const unsigned char *um_font5x7_glyph(char c);

#endif
