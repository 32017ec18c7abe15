#pragma once
// SLICOT (Debian's libslicot-dev) as a test baseline: the CAREX and DAREX benchmark
// generators BB01AD and BB02AD, and the Riccati solvers SB02MD (Schur method on the
// Hamiltonian) and SB02OD (extended pencil, ordered QZ). Test-only: the library itself
// never links SLICOT. Fortran calling convention of gfortran: every argument by pointer,
// LOGICAL as int, the lengths of CHARACTER arguments appended by value.
#include <Eigen/Dense>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

extern "C" {
void bb01ad_(const char* def, int* nr, double* dpar, int* ipar, int* bpar, char* chpar, int* vec, int* n,
             int* m, int* p, double* a, int* lda, double* b, int* ldb, double* c, int* ldc, double* g,
             int* ldg, double* q, int* ldq, double* x, int* ldx, double* dwork, int* ldwork, int* info,
             std::size_t def_len, std::size_t chpar_len);
void bb02ad_(const char* def, int* nr, double* dpar, int* ipar, int* bpar, char* chpar, int* vec, int* n,
             int* m, int* p, double* a, int* lda, double* b, int* ldb, double* c, int* ldc, double* q,
             int* ldq, double* r, int* ldr, double* s, int* lds, double* x, int* ldx, double* dwork,
             int* ldwork, int* info, std::size_t def_len, std::size_t chpar_len);
void sb02od_(const char* dico, const char* jobb, const char* fact, const char* uplo, const char* jobl,
             const char* sort, int* n, int* m, int* p, double* a, int* lda, double* b, int* ldb, double* q,
             int* ldq, double* r, int* ldr, double* l, int* ldl, double* rcond, double* x, int* ldx,
             double* alfar, double* alfai, double* beta, double* s, int* lds, double* t, int* ldt, double* u,
             int* ldu, double* tol, int* iwork, double* dwork, int* ldwork, int* bwork, int* info,
             std::size_t, std::size_t, std::size_t, std::size_t, std::size_t, std::size_t);
void sb02md_(const char* dico, const char* hinv, const char* uplo, const char* scal, const char* sort, int* n,
             double* a, int* lda, double* g, int* ldg, double* q, int* ldq, double* rcond, double* wr,
             double* wi, double* s, int* lds, double* u, int* ldu, int* iwork, double* dwork, int* ldwork,
             int* bwork, int* info, std::size_t, std::size_t, std::size_t, std::size_t, std::size_t);
}

namespace slicot {

/// One Riccati benchmark problem in the form of tfc: A, B, Q, R and the cross weight S
/// (empty when zero), with the exact solution when the collection gives one.
struct RiccatiProblem {
  std::string name;
  std::string notes;
  Eigen::MatrixXd A, B, Q, R, S;
  std::optional<Eigen::MatrixXd> X;
  int info = 0;  ///< the generator's INFO (non-zero: no problem generated)
};

inline std::string trim(const char* text, std::size_t size) {
  std::string s(text, size);
  const auto end = s.find_last_not_of(' ');
  return end == std::string::npos ? std::string() : s.substr(0, end + 1);
}

/// The leading rows x cols of a Fortran array with leading dimension ld.
inline Eigen::MatrixXd leading(const std::vector<double>& v, int rows, int cols, int ld) {
  return Eigen::Map<const Eigen::MatrixXd, 0, Eigen::OuterStride<>>(v.data(), rows, cols, Eigen::OuterStride<>(ld));
}

/// CAREX example nr1.nr2 (BB01AD), with DPAR(1) and IPAR(1) when given, defaults otherwise.
inline RiccatiProblem carex(int nr1, int nr2, std::optional<double> parameter = {},
                            std::optional<int> order = {}) {
  const int nmax = 500;
  int nr[2] = {nr1, nr2};
  double dpar[7] = {0, 0, 0, 0, 0, 0, 0};
  int ipar[3] = {order.value_or(0), 0, 0};
  int bpar[6] = {0, 1, 1, 1, 1, 1};  // B and R factored, Q whole, full storage
  int vec[9] = {};
  char chpar[255];
  std::fill(chpar, chpar + 255, ' ');
  int n = 0, m = 0, p = 0, ld = nmax, ldwork = nmax * nmax, info = 0;
  std::vector<double> a(nmax * nmax), b(nmax * nmax), c(nmax * nmax), g(nmax * nmax), q(nmax * nmax),
      x(nmax * nmax), dwork(ldwork);
  const bool defaults = !parameter && !order;
  if (parameter) dpar[0] = *parameter;
  if (!defaults && !parameter) {  // only the order given: the default parameters of the example
    const double pardef2[9] = {1e-6, 1e-8, 1e6, 1e-7, 0, 1e6, 1e-6, 1e-6, 1};
    const double pardef4[4] = {1, 1e-2, 4, 0};
    if (nr1 == 2) dpar[0] = pardef2[nr2 - 1];
    if (nr1 == 4) dpar[0] = pardef4[nr2 - 1];
  }
  if (nr1 == 4 && nr2 == 1) dpar[1] = 1;  // r of Laub's example 6
  if (nr1 == 4 && nr2 == 2) {             // Rosen/Wang: a, b, c and the beta, gamma intervals
    dpar[0] = 1e-2, dpar[1] = 1, dpar[2] = 1, dpar[3] = 0.2, dpar[4] = 0.3, dpar[5] = 0.2, dpar[6] = 0.3;
    if (parameter) dpar[0] = *parameter;
  }
  if (nr1 == 4 && nr2 == 3) dpar[1] = 4, dpar[2] = 1;  // mu, delta, kappa
  bb01ad_(defaults ? "D" : "N", nr, dpar, ipar, bpar, chpar, vec, &n, &m, &p, a.data(), &ld, b.data(), &ld,
          c.data(), &ld, g.data(), &ld, q.data(), &ld, x.data(), &ld, dwork.data(), &ldwork, &info, 1, 255);
  RiccatiProblem out;
  out.name = "CAREX " + std::to_string(nr1) + "." + std::to_string(nr2);
  out.info = info;
  out.notes = trim(chpar, 255);
  if (info != 0) return out;
  out.A = leading(a, n, n, ld);
  out.B = leading(b, n, m, ld);
  out.R = leading(g, m, m, ld);
  out.Q = leading(q, n, n, ld);
  if (vec[8]) out.X = leading(x, n, n, ld);
  return out;
}

/// DAREX example nr1.nr2 (BB02AD), with DPAR(1) when given, defaults otherwise.
inline RiccatiProblem darex(int nr1, int nr2, std::optional<double> parameter = {},
                            std::optional<int> order = {}) {
  const int nmax = 200;
  int nr[2] = {nr1, nr2};
  double dpar[4] = {0, 0, 0, 0};
  int ipar[3] = {order.value_or(0), 0, 0};
  int bpar[7] = {1, 1, 1, 0, 1, 1, 1};  // Q whole, B and R factored, S returned, full storage
  int vec[10] = {};
  char chpar[255];
  std::fill(chpar, chpar + 255, ' ');
  int n = 0, m = 0, p = 0, ld = nmax, ldwork = nmax * nmax, info = 0;
  std::vector<double> a(nmax * nmax), b(nmax * nmax), c(nmax * nmax), q(nmax * nmax), r(nmax * nmax),
      s(nmax * nmax), x(nmax * nmax), dwork(ldwork);
  const bool defaults = !parameter && !order;
  if (!defaults) {  // the example's defaults (BB02AD), then the parameter given
    if (nr1 == 2) dpar[0] = 1e6;
    if (nr1 == 2 && nr2 == 5) dpar[0] = 1e8, dpar[1] = 1, dpar[2] = 1, dpar[3] = 0.25;
    if (nr1 == 4) dpar[0] = 1;
    if (parameter) dpar[0] = *parameter;
  }
  bb02ad_(defaults ? "D" : "N", nr, dpar, ipar, bpar, chpar, vec, &n, &m, &p, a.data(), &ld, b.data(), &ld,
          c.data(), &ld, q.data(), &ld, r.data(), &ld, s.data(), &ld, x.data(), &ld, dwork.data(), &ldwork,
          &info, 1, 255);
  RiccatiProblem out;
  out.name = "DAREX " + std::to_string(nr1) + "." + std::to_string(nr2);
  out.info = info;
  out.notes = trim(chpar, 255);
  if (info != 0) return out;
  out.A = leading(a, n, n, ld);
  out.B = leading(b, n, m, ld);
  out.Q = leading(q, n, n, ld);
  out.R = leading(r, m, m, ld);
  out.S = leading(s, n, m, ld);
  if (out.S.cwiseAbs().maxCoeff() == 0) out.S.resize(0, 0);
  if (vec[9]) out.X = leading(x, n, n, ld);
  return out;
}

/// SB02OD's answer: X, and INFO (0: a solution; non-zero: SLICOT's refusal).
struct Solution {
  Eigen::MatrixXd X;
  int info = 0;
};

/// SB02OD with B and R (and the cross weight L = S when not empty), continuous ('C') or
/// discrete ('D'), stable eigenvalues first.
inline Solution sb02od(char dico, const Eigen::MatrixXd& A_in, const Eigen::MatrixXd& B_in,
                       const Eigen::MatrixXd& Q_in, const Eigen::MatrixXd& R_in, const Eigen::MatrixXd& S_in) {
  Eigen::MatrixXd A = A_in, B = B_in, Q = Q_in, R = R_in;
  int n = int(A.rows()), m = int(B.cols()), p = 0;
  Eigen::MatrixXd L = S_in.size() ? S_in : Eigen::MatrixXd::Zero(n, m);
  int lda = std::max(1, n), ldr = std::max(1, m), lds = std::max(1, 2 * n + m), ldu = std::max(1, 2 * n);
  Eigen::MatrixXd X(lda, n), S(lds, 2 * n + m), T(lds, 2 * n), U(ldu, 2 * n);
  std::vector<double> alfar(2 * n), alfai(2 * n), beta(2 * n);
  int ldwork = std::max({7 * (2 * n + 1) + 16, 16 * n, 2 * n + m, 3 * m}) * 4;
  std::vector<double> dwork(ldwork);
  std::vector<int> iwork(std::max({1, m, 2 * n})), bwork(2 * n);
  double rcond = 0, tol = 0;
  int info = 0;
  sb02od_(&dico, "B", "N", "U", S_in.size() ? "N" : "Z", "S", &n, &m, &p, A.data(), &lda, B.data(), &lda,
          Q.data(), &lda, R.data(), &ldr, L.data(), &lda, &rcond, X.data(), &lda, alfar.data(), alfai.data(),
          beta.data(), S.data(), &lds, T.data(), &lds, U.data(), &ldu, &tol, iwork.data(), dwork.data(), &ldwork,
          bwork.data(), &info, 1, 1, 1, 1, 1, 1);
  return {X, info};
}

/// SB02MD (continuous, Schur method on the Hamiltonian, general scaling) with G = B R^-1 B^T.
inline Solution sb02md(const Eigen::MatrixXd& A_in, const Eigen::MatrixXd& G_in, const Eigen::MatrixXd& Q_in) {
  Eigen::MatrixXd A = A_in, G = G_in, Q = Q_in;
  int n = int(A.rows()), lda = std::max(1, n), ld2 = std::max(1, 2 * n), ldwork = std::max(2, 6 * n) * 4;
  Eigen::MatrixXd S(ld2, 2 * n), U(ld2, 2 * n);
  std::vector<double> wr(2 * n), wi(2 * n), dwork(ldwork);
  std::vector<int> iwork(2 * n), bwork(2 * n);
  double rcond = 0;
  int info = 0;
  sb02md_("C", "D", "U", "G", "S", &n, A.data(), &lda, G.data(), &lda, Q.data(), &lda, &rcond, wr.data(),
          wi.data(), S.data(), &ld2, U.data(), &ld2, iwork.data(), dwork.data(), &ldwork, bwork.data(), &info, 1,
          1, 1, 1, 1);
  return {Q, info};
}

}  // namespace slicot
