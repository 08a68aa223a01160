// The V(2,2)-cycle of the fluid's multigrid, used as a stationary iteration
// x <- x + V(b - A x), reduces the residual of the MAC-grid Poisson and
// Helmholtz problems by a factor bounded independently of N. The solver's
// acceptance value is 0.15 for every case; the measured factors
// (doc/verification.md, contrib/benchmarks/fluid_study.py mg) are 0.0006 to
// 0.11, so 0.15 let a factor 2.8 times the measured one pass. Each case
// therefore has its own bound in the table below (none above 0.15). The
// same holds for the V-cycle in single precision (MultigridParameters::
// single_precision: float levels, with the residual of the iteration in
// double), which reaches the 1e-8 reduction of measure_vcycle_factor as
// iterative refinement does.
#include <ifed/fluid/multigrid.h>

#include <cmath>
#include <iomanip>
#include <sstream>

#include "../tests.h"

using namespace ifed::fluid;

/**
 * The bound of each case: the measured factor (the largest over the grid
 * sizes of the case: 32, 64, 128 in 2D, 16, 32 in 3D; the same to 6 digits
 * on 1 and 2 ranks) + 30 %, rounded up to 2 significant digits; measured
 * with this test (its stdout) on 1 and 2 ranks. The V-cycle in single
 * precision measures the same factors to 1e-6 and has the same bound. A
 * case's factor above its bound is a regression of the multigrid (or a
 * change of it that needs new measurements).
 */
struct Bound
{
  unsigned int dim;
  const char  *bc;
  int          centring; // -1 pressure, 0 velocity
  double       alpha;
  double       factor;
};

//                      measured (largest over N), double | single
const Bound bounds[] = {{2, "wall", -1, 0.0, 0.043},     // 0.032579 | 0.032579
                        {2, "wall", -1, 1e4, 0.038},     // 0.028619 | 0.028619
                        {2, "wall", 0, 0.0, 0.076},      // 0.058284 | 0.058284
                        {2, "wall", 0, 1e4, 0.037},      // 0.027904 | 0.027904
                        {2, "open", -1, 0.0, 0.080},     // 0.060977 | 0.060977
                        {2, "open", -1, 1e4, 0.037},     // 0.027894 | 0.027893
                        {2, "open", 0, 0.0, 0.029},      // 0.022190 | 0.022190
                        {2, "open", 0, 1e4, 0.037},      // 0.028374 | 0.028374
                        {2, "periodic", -1, 0.0, 0.053}, // 0.040530 | 0.040530
                        {2, "periodic", -1, 1e4, 0.038}, // 0.028857 | 0.028857
                        {2, "periodic", 0, 0.0, 0.039},  // 0.029550 | 0.029550
                        {2, "periodic", 0, 1e4, 0.038},  // 0.028857 | 0.028857
                        {3, "wall", -1, 0.0, 0.071},     // 0.054109 | 0.054109
                        {3, "wall", -1, 1e4, 0.032},     // 0.024287 | 0.024287
                        {3, "wall", 0, 0.0, 0.15},       // 0.110793 | 0.110793
                        {3, "wall", 0, 1e4, 0.032},      // 0.023932 | 0.023932
                        {3, "open", -1, 0.0, 0.15},      // 0.108935 | 0.108935
                        {3, "open", -1, 1e4, 0.032},     // 0.023900 | 0.023900
                        {3, "open", 0, 0.0, 0.13},       // 0.098755 | 0.098756
                        {3, "open", 0, 1e4, 0.032},      // 0.024369 | 0.024369
                        {3, "periodic", -1, 0.0, 0.085}, // 0.064988 | 0.064987
                        {3, "periodic", -1, 1e4, 0.033}, // 0.025338 | 0.025338
                        {3, "periodic", 0, 0.0, 0.085},  // 0.064985 | 0.064985
                        {3, "periodic", 0, 1e4, 0.033}}; // 0.025338 | 0.025338

/** The bound of a case from the table (0, which no factor meets, if it has
 * none). */
double
bound(const unsigned int dim,
      const std::string &bc,
      const int          centring,
      const double       alpha)
{
  for (const Bound &b : bounds)
    if (b.dim == dim && b.bc == bc && b.centring == centring &&
        b.alpha == alpha)
      return b.factor;
  return 0;
}

double
factor(const unsigned int dim,
       const int          N,
       const int          centring,
       const std::string &bc,
       const double       alpha,
       MPI_Comm           comm,
       const bool         single)
{
  std::array<bool, 3> periodic{
    {bc == "periodic", bc == "periodic", bc == "periodic"}};
  Index3       n{{N, N, dim == 3 ? N : 1}};
  Layout       L    = decompose(comm, dim, n, periodic, 4);
  const double h    = 1.0 / N;
  OpenTest     open = [&](unsigned int, const std::array<double, 3> &) {
    return bc == "open";
  };
  MultigridParameters prm;
  prm.single_precision = single;
  Multigrid mg(L, centring, {{0, 0, 0}}, h, open, prm);
  mg.set_coefficients(alpha, 1.0);
  return measure_vcycle_factor(mg, L, centring);
}

/** @p x with 2 significant digits, as in the table. */
std::string
two_digits(const double x)
{
  std::ostringstream s;
  s << std::setprecision(2) << x;
  return s.str();
}

int
main(int argc, char **argv)
{
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  const bool                               root =
    dealii::Utilities::MPI::this_mpi_process(MPI_COMM_WORLD) == 0;
  if (root)
    ifed_tests::initlog();
  for (const unsigned int dim : {2u, 3u})
    for (const std::string bc : {"wall", "open", "periodic"})
      for (const int centring : {-1, 0})
        for (const double alpha : {0.0, 1e4})
          for (const bool single : {false, true})
            {
              const double bound_f = bound(dim, bc, centring, alpha);
              bool         ok      = bound_f > 0;
              std::string  values;
              for (const int N : dim == 2 ? std::vector<int>{32, 64, 128}
                                          : std::vector<int>{16, 32})
                {
                  const double f =
                    factor(dim, N, centring, bc, alpha, MPI_COMM_WORLD, single);
                  ok = ok && f <= bound_f;
                  values += " " + std::to_string(f);
                }
              if (root)
                {
                  dealii::deallog
                    << dim << "D " << bc
                    << (centring < 0 ? " pressure" : " velocity")
                    << " alpha=" << alpha << (single ? " single" : "")
                    << ": factor <= " << two_digits(bound_f) << " "
                    << ifed_tests::yes(ok) << std::endl;
                  std::cout << dim << "D " << bc << " c" << centring << " a"
                            << alpha << (single ? " single" : "") << values
                            << "\n";
                }
            }
}
