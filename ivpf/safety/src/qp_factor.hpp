#pragma once
// The factorisations behind qp::solve (qp.cpp): the Cholesky factor L of G, and the updates of
// J = L^-T Q and R by Givens rotations when solve adds or drops an active constraint (section 4
// of Goldfarb & Idnani, 1983). Internal to the library.
#include "ivpf/safety/qp.hpp"

namespace ivpf::safety::qp::factor {

// Cholesky factor of the lower triangle of G, with the pivot test of kPositiveDefiniteTol.
bool cholesky(const Mat& G, Mat& L) noexcept;

// Adds n_p, whose d = J^T n_p is in w.d, as active constraint number q: rotations in the
// columns q..kN-1 of J zero d below position q (J+ = J Q^T), then d's
// first q+1 entries are R's new column.
void add_constraint(Workspace& w, int q) noexcept;

// Drops active constraint number k of q: R loses column k and turns upper Hessenberg in the
// columns k..q-2; rotations of rows (j, j+1) restore it, and the same rotations of J's columns
// (j, j+1) keep J^T N_A = [R; 0]. The multipliers (the pending one at q included) and the
// index list shift down by one.
void drop_constraint(Workspace& w, int k, int q) noexcept;

}  // namespace ivpf::safety::qp::factor
