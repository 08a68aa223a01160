// The fused red-black Gauss-Seidel smoother (both colours in one pass over
// the arrays, MultigridParameters::fused_smoothing = true, the default) does
// the same arithmetic as a red pass followed by a black pass: one V-cycle of
// each, applied to the same deterministic right-hand side, gives the same
// result for every boundary kind (wall, open, periodic), both centrings
// (cell-centred pressure, face-centred velocity), Poisson and Helmholtz, 2D
// and 3D, on 1 and 2 ranks: with one exchange per sweep across the ranks
// (the red points of the neighbour's first ghost plane updated here too),
// and with two (the black points next to the ranks' common side waiting for
// the second exchange). The bound 1e-14 relative is round-off
// (the two should agree bit for bit; a misplaced update differs by O(1e-2),
// as the open-boundary velocity case did before its node sides were
// deferred). The same holds in single precision (MultigridParameters::
// single_precision: the float cycles, fused against two-pass, bit for bit),
// and the float V-cycle agrees with the double one to 1e-4 relative: float
// round-off (unit 6e-8) grown through a cycle of some hundred operations per
// point stays below 1e-5 (measured: up to 1.5e-6 on 1 and 2 ranks), a misplaced
// update is O(1e-2) (a float ghost exchange that copies half its plane: all 42
// cases fail both checks on 2 ranks).
#include <ifed/fluid/multigrid.h>

#include <algorithm>
#include <cmath>

#include "../tests.h"

using namespace ifed::fluid;

double
vcycle_difference(const unsigned int dim,
                  const int          N,
                  const int          centring,
                  const std::string &bc,
                  const double       alpha,
                  MPI_Comm           comm,
                  double            &worst_single)
{
  std::array<bool, 3> periodic{
    {bc == "periodic", bc == "periodic", bc == "periodic"}};
  Index3   n{{N, N, dim == 3 ? N : 1}};
  Layout   L    = decompose(comm, dim, n, periodic, 4);
  OpenTest open = [&](unsigned int, const std::array<double, 3> &) {
    return bc == "open";
  };
  // 0: two passes (the reference); 1: fused, one exchange per sweep across
  // ranks (the default); 2: fused, two exchanges per sweep (Overlap exchange
  // = false). Coarse levels gathered from 8192 cells down (the default), or
  // kept distributed down to boxes two cells thin (gather_cells = 8).
  // Variants 3-5: the same three in single precision.
  double worst = 0;
  for (const unsigned int gather : {8192u, 8u})
    {
      std::vector<double> x[6];
      for (const int variant : {0, 1, 2, 3, 4, 5})
        {
          MultigridParameters prm;
          prm.fused_smoothing  = variant % 3 > 0;
          prm.overlap_exchange = variant % 3 != 2;
          prm.single_precision = variant >= 3;
          prm.gather_cells     = gather;
          Multigrid mg(L, centring, {{0, 0, 0}}, 1.0 / N, open, prm);
          mg.set_coefficients(alpha, 1.0);
          std::vector<double> b = deterministic_rhs(mg, L, centring);
          x[variant].assign(L.size, 0.0);
          mg.vcycle(b.data(), x[variant].data());
        }
      auto relative = [&](const int variant, const int reference) {
        std::vector<double> diff(L.size);
        for (std::size_t m = 0; m < L.size; ++m)
          diff[m] = x[variant][m] - x[reference][m];
        return std::sqrt(L.dot(centring, diff.data(), diff.data())) /
               std::sqrt(
                 L.dot(centring, x[reference].data(), x[reference].data()));
      };
      for (const int variant : {1, 2})
        worst = std::max(worst, relative(variant, 0));
      for (const int variant : {4, 5})
        worst = std::max(worst, relative(variant, 3));
      worst_single = std::max(worst_single, relative(3, 0));
    }
  return worst;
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
      for (const int centring : dim == 3 ? std::vector<int>{-1, 0, 1, 2}
                                         : std::vector<int>{-1, 0, 1})
        for (const double alpha : {0.0, 1e4})
          {
            // odd and even sizes of the coarse levels: 2D 64 and 48, 3D 16 and
            // 24
            double worst = 0, worst_single = 0;
            for (const int N :
                 dim == 2 ? std::vector<int>{48, 64} : std::vector<int>{16, 24})
              worst = std::max(
                worst,
                vcycle_difference(
                  dim, N, centring, bc, alpha, MPI_COMM_WORLD, worst_single));
            if (root)
              {
                dealii::deallog << dim << "D " << bc << " centring " << centring
                                << " alpha=" << alpha << ": fused = two-pass "
                                << ifed_tests::yes(worst <= 1e-14)
                                << ", single = double to 1e-4 "
                                << ifed_tests::yes(worst_single <= 1e-4)
                                << std::endl;
                std::cout << dim << "D " << bc << " c" << centring << " a"
                          << alpha << " " << worst << " " << worst_single
                          << "\n";
              }
          }
}
