// Subspace (closed-form) line-spectrum estimators for uniformly spaced samples
//   x_n = sum_k c_k z_k^n,  n = 0..N-1,
// which is the phasor model at f_n = f0 + n df with z_k = exp(-j 2 pi df 2 r_k / c) and
// c_k = a_k exp(-j 2 pi f0 2 r_k / c) (thesis eq. 4.13, 5.11). Each returns K poles z_k (any
// order), or an empty vector when N < 2K + 1 or K < 1. Complexity per pixel is that of one SVD
// or eigendecomposition of an (L+1) x O(N) matrix, L the pencil parameter: O(N^3) worst case,
// O(N K^2) in practice for the small N of ToF.
#pragma once

#include <complex>
#include <vector>

#include <Eigen/Core>

namespace tof::solvers {

// Minimum number of uniformly spaced samples for K returns (thesis sec. 5.3.3: 2K + 1).
inline constexpr int min_samples(int K) { return 2 * K + 1; }

// Pencil parameter L (rows of the shift-invariant subspace): max(K, round(N / 3)), which keeps
// N - L >= K + 1 for N >= 2K + 1 (Hua & Sarkar 1990 recommend N/3 <= L <= N/2 for noise).
int pencil_parameter(int N, int K);

// Forward-backward snapshot matrix (L+1) x 2(N-L): column j < N-L is x_{j..j+L}; column
// N-L+j is J conj(x_{j..j+L}) (exchange J), valid because |z_k| = 1 for ToF poles, so
// backward snapshots span the same Vandermonde subspace.
Eigen::MatrixXcd fb_snapshots(const Eigen::VectorXcd& x, int L);

// Prony / annihilating filter (thesis sec. 5.3.3, eq. 5.11): q spans the (least-squares) null
// space of the (N-K) x (K+1) Toeplitz matrix [x_{l-i}], l = K..N-1, i = 0..K; the poles are the
// roots of Q(z) = sum_i q_i z^{-i} (companion-matrix eigenvalues).
std::vector<std::complex<double>> prony_poles(const Eigen::VectorXcd& x, int K);

// Matrix pencil (Hua & Sarkar 1990, the thesis' "Matrix Pencils" [76]) with TLS rank-K
// truncation of the forward-backward snapshot matrix: U_s = K principal left singular vectors,
// poles = eig(U_s[0:L)^+ U_s[1:L+1)).
// Computed in the unitary real-valued form (Lee 1980; Haardt & Nossek 1995, "Unitary ESPRIT:
// how to obtain increased estimation accuracy with a reduced computational burden", IEEE TSP
// 43(5)): the forward-backward covariance R = X X^H is centro-Hermitian, so C = Q^H R Q is real
// symmetric for the sparse unitary Q of Haardt & Nossek eq. (7)-(8); U_s = Q E_s with E_s the K
// principal eigenvectors of C. This is the same subspace, hence the same poles (to rounding), as
// the complex SVD of X. The subspace comes from orthogonal iteration on C^2 (Golub & Van Loan
// sec. 8.2.4; stopped when the estimated basis error left is <= 1e-13, else the full real
// symmetric eigendecomposition); R is built in O(N L) from the Toeplitz structure of the
// snapshots (C = 2 Re(Q^H F Q) from the forward part F alone), in plain loops on a stack workspace
// for L + 1 <= 24. The K x K pole matrix uses Sherman-Morrison for U1^+ and closed-form
// eigenvalues for K <= 3 (quadratic; Cardano + Newton polishing, with the complex Schur QR as
// fallback), the QR otherwise.
std::vector<std::complex<double>> mpencil_poles(const Eigen::VectorXcd& x, int K);

// TLS-ESPRIT (Roy & Kailath 1989) on the forward-backward sample covariance
// R = X X^H / (2 (N - L)): E_s = K principal eigenvectors, [E1 E2] = V S W^H, Psi = -W12 W22^-1,
// poles = eig(Psi).
std::vector<std::complex<double>> esprit_poles(const Eigen::VectorXcd& x, int K);
// Same with an explicit pencil parameter L (covariance size L + 1, "subspace size" of other
// libraries), K <= L <= N - 1; empty otherwise.
std::vector<std::complex<double>> esprit_poles(const Eigen::VectorXcd& x, int K, int L);

// Cadzow's composite property mapping (Cadzow 1988, thesis ref. [75]): alternately project
// the (L+1) x (N-L) Hankel lift (L = N/2) onto rank K (truncated SVD) and back onto Hankel
// structure (anti-diagonal means), until s_{K+1} / s_K < tol, an iteration moves the sequence
// by less than 1e-6 of its norm, or max_iterations. Returns the
// denoised sequence (size N); x unchanged when N < 2K + 1.
Eigen::VectorXcd cadzow_denoise(const Eigen::VectorXcd& x, int K, int max_iterations, double tol);

}  // namespace tof::solvers
