// hemoscale — coupling/fluid_membrane/exact_geometry.hpp
/// \file
/// \brief The exact link-triangle predicates of the link search (fixed-point node coordinates,
/// integer edge functions, the lexicographic tie rule): a link through an edge or a vertex counts
/// exactly once. Internal to coupling/fluid_membrane (link_search.cpp, inside_flags.cpp).
#pragma once

#include <Kokkos_Core.hpp>

#include <cmath>

namespace hemoscale::fluid_membrane::exact {

using i128 = __int128;
constexpr int kBits = 16;                      ///< fixed point: 2^-16 node spacings
constexpr long long kOne = 1LL << kBits;
constexpr double kMaxCoord = double(1L << 14);  ///< |X| bound: keeps every determinant below 2^110

KOKKOS_INLINE_FUNCTION int sgn(i128 v) { return (v > 0) - (v < 0); }
/// Sign of v . delta for delta = eps (1, eps, eps^2): the first non-zero component decides.
KOKKOS_INLINE_FUNCTION int lex(i128 x, i128 y, i128 z) { return x != 0 ? sgn(x) : (y != 0 ? sgn(y) : sgn(z)); }
KOKKOS_INLINE_FUNCTION long long floor_fp(long long v) { return v >= 0 ? v / kOne : -((-v + kOne - 1) / kOne); }
KOKKOS_INLINE_FUNCTION long long ceil_fp(long long v) { return -floor_fp(-v); }

/// Exact test of the segment from fixed-point lattice node P along c (length one link) against the
/// triangle (A, B, C) (fixed point). On a hit: fraction t along the segment and barycentric weights.
/// Edge function of edge u -> v (relative to P): E = c . (u x v); the translation of the lattice by
/// delta adds delta . (c x (v - u)) (exactly linear), whose sign breaks a tie E = 0.
KOKKOS_INLINE_FUNCTION bool segment_hits(const long long* A, const long long* B, const long long* C,
                                         const long long* P, const int* c, bool ties, double& t, double* w)
{
    i128 a[3], b[3], d[3];
    for (int k = 0; k < 3; ++k) {
        a[k] = i128(A[k]) - P[k];
        b[k] = i128(B[k]) - P[k];
        d[k] = i128(C[k]) - P[k];
    }
    const i128 e1[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    const i128 e2[3] = {d[0] - a[0], d[1] - a[1], d[2] - a[2]};
    const i128 n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
    const i128 cn = c[0] * n[0] + c[1] * n[1] + c[2] * n[2];
    if (cn == 0) return false; // triangle parallel to the link (or degenerate): the translated line misses it
    i128 E[3];
    int s[3];
    const i128* u[3] = {a, b, d};
    for (int e = 0; e < 3; ++e) {
        const i128* p = u[e];
        const i128* q = u[(e + 1) % 3];
        E[e] = c[0] * (p[1] * q[2] - p[2] * q[1]) + c[1] * (p[2] * q[0] - p[0] * q[2]) + c[2] * (p[0] * q[1] - p[1] * q[0]);
        s[e] = sgn(E[e]);
        if (s[e] == 0 && ties) {
            const i128 g[3] = {q[0] - p[0], q[1] - p[1], q[2] - p[2]};
            s[e] = lex(c[1] * g[2] - c[2] * g[1], c[2] * g[0] - c[0] * g[2], c[0] * g[1] - c[1] * g[0]);
        }
    }
    if (ties) {
        if (!(s[0] == s[1] && s[1] == s[2])) return false;
    } else if (!((s[0] >= 0 && s[1] >= 0 && s[2] >= 0) || (s[0] <= 0 && s[1] <= 0 && s[2] <= 0))) {
        return false;
    }
    // Sides of the end nodes: D = n . (X - A); a node on the plane takes the side of delta.
    const i128 na = n[0] * a[0] + n[1] * a[1] + n[2] * a[2];
    const i128 ncs = cn * kOne; // n . (c in fixed point)
    const i128 D0 = -na, D1 = ncs - na;
    const int tie = lex(n[0], n[1], n[2]);
    const int s0 = D0 != 0 ? sgn(D0) : tie, s1 = D1 != 0 ? sgn(D1) : tie;
    if (s0 == s1) return false;
    t = double(na) / double(ncs);
    t = t < 0.0 ? 0.0 : (t > 1.0 ? 1.0 : t);
    // Weight of a vertex: the edge function of the opposite edge (E[1]: B->C for A, ...).
    const double inv = 1.0 / double(cn);
    w[0] = double(E[1]) * inv;
    w[1] = double(E[2]) * inv;
    w[2] = double(E[0]) * inv;
    return true;
}

KOKKOS_INLINE_FUNCTION int sgn64(long long v) { return (v > 0) - (v < 0); }
KOKKOS_INLINE_FUNCTION int lex64(long long x, long long y, long long z) { return x != 0 ? sgn64(x) : (y != 0 ? sgn64(y) : sgn64(z)); }

/// The edge-function part of segment_hits (with ties) for the whole lattice line through P along
/// c: E = c . (p x q) does not change when P moves along c, so it decides every link of the line
/// at once. 64-bit exact for coordinates relative to P below 2^28 (products below 2^56).
KOKKOS_INLINE_FUNCTION bool line_hits(const long long (*V)[3], const long long* P, const int* c)
{
    long long a[3], b[3], d[3];
    for (int k = 0; k < 3; ++k) {
        a[k] = V[0][k] - P[k];
        b[k] = V[1][k] - P[k];
        d[k] = V[2][k] - P[k];
    }
    const long long* u[3] = {a, b, d};
    int s[3];
    for (int e = 0; e < 3; ++e) {
        const long long* p = u[e];
        const long long* q = u[(e + 1) % 3];
        const long long E = c[0] * (p[1] * q[2] - p[2] * q[1]) + c[1] * (p[2] * q[0] - p[0] * q[2]) +
                            c[2] * (p[0] * q[1] - p[1] * q[0]);
        s[e] = sgn64(E);
        if (s[e] == 0) {
            const long long g[3] = {q[0] - p[0], q[1] - p[1], q[2] - p[2]};
            s[e] = lex64(c[1] * g[2] - c[2] * g[1], c[2] * g[0] - c[0] * g[2], c[0] * g[1] - c[1] * g[0]);
        }
        if (e > 0 && s[e] != s[0]) return false;
    }
    return true;
}

/// Per-triangle link crossings: Fill = false counts, Fill = true writes at the triangle's offset.
/// Fast path (ties on, triangle below kFastExtent): for each pair direction q, the lattice lines
/// along c_q through the box of candidate start nodes (one representative node per line, on the
/// box's first plane across the line's leading axis d0) are tested with line_hits; on a hit line the
/// plane's side D(m) = m n.c - n.a is linear in the step m along the line, so exactly one link
/// [P0 + m c, P0 + (m + 1) c] has its ends on opposite sides (the tie rule of segment_hits
/// included); only that link gets the exact test. The hits are those of the full box walk (the
/// slow path, kept for large triangles and the naive test), in another order within the triangle.
/// On a hit line through P0 (relative coordinates Pr): the start fl in [0, span] of the link whose
/// ends lie on opposite sides of the plane, and its fraction f = n.a / (n.c kOne) (segment_hits'
/// rounding: the exact integer, then one division). D(m) = m ncs - na0 with na0 = n.(A - P0);
/// fl = floor(na0 / ncs) from a double estimate corrected exactly, less one when D(fl) = 0 and the
/// node on the plane takes the side of D(fl + 1) (the tie rule of segment_hits). T: long long
/// when |na0|, |ncs| < 2^62 are guaranteed (narrow triangles), else __int128.
template <class T>
KOKKOS_INLINE_FUNCTION bool locate(const long long* n, const long long* R0, const long long* Pr, long long cn,
                                   int tie_side, double dncs, long span, long& fl_out, double& f)
{
    const T ncs = T(cn) * kOne;
    const T na0 = T(n[0]) * (R0[0] - Pr[0]) + T(n[1]) * (R0[1] - Pr[1]) + T(n[2]) * (R0[2] - Pr[2]);
    const double est = std::floor((double(n[0]) * double(R0[0] - Pr[0]) + double(n[1]) * double(R0[1] - Pr[1]) +
                                   double(n[2]) * double(R0[2] - Pr[2])) / dncs); // corrected below
    if (!(est >= -2.0 && est <= double(span) + 2.0)) return false; // far outside [0, span]
    long fl = long(est);
    // floor: fl ncs <= na0 < (fl + 1) ncs for ncs > 0 (reversed for ncs < 0)
    if (ncs > 0) {
        while (T(fl) * ncs > na0) --fl;
        while (T(fl + 1) * ncs <= na0) ++fl;
    } else {
        while (T(fl) * ncs < na0) --fl;
        while (T(fl + 1) * ncs >= na0) ++fl;
    }
    const T rem = na0 - T(fl) * ncs; // 0 when D(fl) = 0
    if (rem == 0 && tie_side == (ncs > 0 ? 1 : -1)) fl -= 1;
    if (fl < 0 || fl > span) return false;
    const T na = na0 - T(fl) * ncs;
    // the correctly rounded double of na (int64's conversion when it fits: the same value)
    const bool small = na >= -(T(1) << 62) && na < (T(1) << 62);
    f = (small ? double((long long)na) : double(na)) / dncs;
    f = f < 0.0 ? 0.0 : (f > 1.0 ? 1.0 : f);
    fl_out = fl;
    return true;
}

constexpr long long kFastExtent = 1LL << 26; ///< triangles below 1024 spacings take the 64-bit line walk

} // namespace hemoscale::fluid_membrane::exact
