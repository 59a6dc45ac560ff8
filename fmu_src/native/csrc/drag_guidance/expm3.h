/* exp(A) of a 3x3 matrix: scaling and squaring with Pade approximants (Higham 2005). */
#ifndef EXPM3_H
#define EXPM3_H
void expm3(const double a[3][3], double out[3][3]);
#endif
