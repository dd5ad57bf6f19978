/* base64.c -- a small strict base64 decoder (for VTK XML's binary data). */
#include "io/io.h"
#include "umbra.h"

#include <stdio.h>
#include <string.h>

static int b64_value(unsigned char c)
{
    if (c >= 'A' && c <= 'Z') return c - 'A';
    if (c >= 'a' && c <= 'z') return c - 'a' + 26;
    if (c >= '0' && c <= '9') return c - '0' + 52;
    if (c == '+') return 62;
    if (c == '/') return 63;
    return -1;
}

static int is_space(char c)
{
    return c == ' ' || c == '\t' || c == '\n' || c == '\r';
}

void um_b64_init(um_b64 *b, const char *s, size_t len)
{
    memset(b, 0, sizeof *b);
    b->s = s;
    b->len = len;
}

/* Decode the next quad into b->carry; 0, or -1 with *why. */
static int next_quad(um_b64 *b, const char **why)
{
    unsigned char q[4];
    int n = 0;
    while (n < 4) {
        while (b->pos < b->len && is_space(b->s[b->pos])) b->pos++;
        if (b->pos >= b->len) {
            *why = n ? "the base64 text ends in the middle of a group of four characters"
                     : "the base64 text ends before all the data";
            return -1;
        }
        q[n++] = (unsigned char)b->s[b->pos++];
    }
    int v[4], pad = 0;
    for (int i = 0; i < 4; i++) {
        if (q[i] == '=') {
            /* Padding only in the last two places, and "x=y=" is wrong. */
            if (i < 2 || (i == 2 && q[3] != '=')) { *why = "misplaced '=' padding in the base64 text"; return -1; }
            v[i] = 0;
            pad++;
        } else {
            v[i] = b64_value(q[i]);
            if (v[i] < 0) { *why = "a character that is not base64"; return -1; }
        }
    }
    uint32_t w = (uint32_t)v[0] << 18 | (uint32_t)v[1] << 12 | (uint32_t)v[2] << 6 | (uint32_t)v[3];
    /* Canonical encoding: the bits that padding drops must be zero. */
    if ((pad == 1 && (w & 0xff)) || (pad == 2 && (w & 0xffff))) {
        *why = "non-zero padding bits in the base64 text";
        return -1;
    }
    b->carry[0] = (unsigned char)(w >> 16);
    b->carry[1] = (unsigned char)(w >> 8);
    b->carry[2] = (unsigned char)w;
    b->ncarry = 3 - pad;
    b->carry_at = 0;
    return 0;
}

int um_b64_read(um_b64 *b, void *out, size_t n, const char **why)
{
    unsigned char *dst = out;
    static const char *dummy;
    if (!why) why = &dummy;
    while (n > 0) {
        if (b->carry_at >= b->ncarry) {
            /* Fast path: whole quads of clean text straight into dst. */
            while (n >= 3 && b->pos + 4 <= b->len) {
                const unsigned char *s = (const unsigned char *)b->s + b->pos;
                int v0 = b64_value(s[0]), v1 = b64_value(s[1]), v2 = b64_value(s[2]), v3 = b64_value(s[3]);
                if ((v0 | v1 | v2 | v3) < 0) break;
                uint32_t w = (uint32_t)v0 << 18 | (uint32_t)v1 << 12 | (uint32_t)v2 << 6 | (uint32_t)v3;
                dst[0] = (unsigned char)(w >> 16);
                dst[1] = (unsigned char)(w >> 8);
                dst[2] = (unsigned char)w;
                dst += 3;
                n -= 3;
                b->pos += 4;
            }
            if (n == 0) break;
            if (next_quad(b, why)) return -1;
            if (b->ncarry == 0) continue;
        }
        while (n > 0 && b->carry_at < b->ncarry) {
            *dst++ = b->carry[b->carry_at++];
            n--;
        }
    }
    return 0;
}

int um_b64_at_end(const um_b64 *b)
{
    if (b->carry_at < b->ncarry) return 0;
    for (size_t i = b->pos; i < b->len; i++)
        if (!is_space(b->s[i])) return 0;
    return 1;
}
