// The V(2,2)-cycle of the fluid's multigrid, used as a stationary iteration
// x <- x + V(b - A x), reduces the residual of the MAC-grid Poisson and
// Helmholtz problems by a factor bounded independently of N. The bound 0.15
// is the acceptance value (issue 3); the measured factors are in
// doc/verification.md (contrib/benchmarks/fluid_study.py mg). The same
// bound for the V-cycle in single precision (MultigridParameters::
// single_precision: float levels, with the residual of the iteration in
// double), which reaches the 1e-8 reduction of measure_vcycle_factor as
// iterative refinement does.
#include <ifed/fluid/multigrid.h>

#include "../tests.h"

#include <cmath>

using namespace ifed::fluid;

double
factor(const unsigned int dim, const int N, const int centring, const std::string &bc,
       const double alpha, MPI_Comm comm, const bool single)
{
  std::array<bool, 3> periodic{{bc == "periodic", bc == "periodic", bc == "periodic"}};
  Index3              n{{N, N, dim == 3 ? N : 1}};
  Layout              L = decompose(comm, dim, n, periodic, 4);
  const double        h = 1.0 / N;
  OpenTest            open = [&](unsigned int, const std::array<double, 3> &) { return bc == "open"; };
  MultigridParameters prm;
  prm.single_precision = single;
  Multigrid           mg(L, centring, {{0, 0, 0}}, h, open, prm);
  mg.set_coefficients(alpha, 1.0);
  return measure_vcycle_factor(mg, L, centring);
}

int
main(int argc, char **argv)
{
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  const bool root = dealii::Utilities::MPI::this_mpi_process(MPI_COMM_WORLD) == 0;
  if (root)
    ifed_tests::initlog();
  for (const unsigned int dim : {2u, 3u})
    for (const std::string bc : {"wall", "open", "periodic"})
      for (const int centring : {-1, 0})
        for (const double alpha : {0.0, 1e4})
          for (const bool single : {false, true})
          {
            bool   ok = true;
            std::string values;
            for (const int N : dim == 2 ? std::vector<int>{32, 64, 128} : std::vector<int>{16, 32})
              {
                const double f = factor(dim, N, centring, bc, alpha, MPI_COMM_WORLD, single);
                ok = ok && f <= 0.15;
                values += " " + std::to_string(f);
              }
            if (root)
              {
                dealii::deallog << dim << "D " << bc << (centring < 0 ? " pressure" : " velocity")
                                << " alpha=" << alpha << (single ? " single" : "")
                                << ": factor <= 0.15 " << (ok ? "yes" : "NO")
                                << std::endl;
                std::cout << dim << "D " << bc << " c" << centring << " a" << alpha << (single ? " single" : "")
                          << values << "\n";
              }
          }
}
