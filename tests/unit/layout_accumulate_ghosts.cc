// Layout::accumulate_ghosts(), the reverse ghost exchange of the coupling's
// spreading: every rank adds a value w(G, r) = (1 + G) (1 + r) to each
// entry it stores (owned and ghost) whose global index G exists (a wall or
// open side discards what lies beyond it; a periodic side wraps). After the
// accumulation each owned entry must equal the sum over all ranks of the
// values they put at G, enumerated here from every rank's box (boxes()) and
// the ghost width alone, independently of the exchange. The sums are of
// integers below 2^53: exact, so the check is equality. Cell- and
// face-centred arrays, 2D and 3D, periodic and walled sides, ghost widths
// 1 to 4 (the kernels' reach); also the sum over owned entries equals the
// sum of all values put at existing entries (nothing lost or counted twice).
#include <ifed/fluid/grid.h>

#include <iostream>

#include "../tests.h"

using ifed::fluid::Index3;

int
main(int argc, char **argv)
{
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  const MPI_Comm                           comm = MPI_COMM_WORLD;
  const int rank = dealii::Utilities::MPI::this_mpi_process(comm);
  if (rank == 0)
    ifed_tests::initlog();
  struct Case
  {
    unsigned int        dim;
    Index3              n;
    std::array<bool, 3> periodic;
    int                 ghost;
  };
  const std::vector<Case> cases{{2, {{16, 8, 1}}, {{true, true, false}}, 3},
                                {2, {{16, 16, 1}}, {{false, true, false}}, 2},
                                {2, {{8, 32, 1}}, {{false, false, false}}, 4},
                                {3, {{8, 8, 16}}, {{true, true, true}}, 3},
                                {3, {{8, 8, 16}}, {{true, false, false}}, 2},
                                {3, {{8, 16, 8}}, {{false, false, true}}, 1}};
  for (const Case &c : cases)
    {
      const ifed::fluid::Layout L =
        ifed::fluid::decompose(comm, c.dim, c.n, c.periodic, c.ghost);
      const auto boxes = L.boxes();
      for (int centring = -1; centring < int(c.dim); ++centring)
        {
          // global extent of the array and the wrap of a stored index
          Index3 extent = c.n;
          if (centring >= 0 && !c.periodic[centring])
            extent[centring] += 1;
          const auto wrap = [&](Index3 g, Index3 &out) {
            for (unsigned int d = 0; d < c.dim; ++d)
              {
                if (c.periodic[d])
                  g[d] = ((g[d] % c.n[d]) + c.n[d]) % c.n[d];
                else if (g[d] < 0 || g[d] >= extent[d])
                  return false;
              }
            out = g;
            return true;
          };
          const auto linear = [&](const Index3 &g) {
            return double(g[0] + extent[0] * (g[1] + extent[1] * g[2]));
          };
          // stored range of rank r: its box widened by the ghosts, plus the
          // upper boundary face that is stored in the ghost band anyway
          const auto stored =
            [&](const std::array<Index3, 2> &box, Index3 &b, Index3 &e) {
              for (unsigned int d = 0; d < 3; ++d)
                {
                  const int g = d < c.dim ? c.ghost : 0;
                  b[d]        = box[0][d] - g;
                  e[d]        = box[1][d] + g;
                }
            };
          std::vector<double> a(L.size, 0.0);
          double              put = 0;
          {
            Index3 b, e;
            stored(boxes[rank], b, e);
            for (int k = b[2]; k < e[2]; ++k)
              for (int j = b[1]; j < e[1]; ++j)
                for (int i = b[0]; i < e[0]; ++i)
                  {
                    Index3 G;
                    if (!wrap({{i, j, k}}, G))
                      continue;
                    const double w = (1 + linear(G)) * (1 + rank);
                    a[L.index(i, j, k)] += w;
                    put += w;
                  }
          }
          L.accumulate_ghosts(a);
          // the expected sums of the owned entries
          Index3 ob, oe;
          L.owned_range(centring, ob, oe);
          unsigned int wrong = 0;
          for (int k = ob[2]; k < oe[2]; ++k)
            for (int j = ob[1]; j < oe[1]; ++j)
              for (int i = ob[0]; i < oe[0]; ++i)
                {
                  double expected = 0;
                  for (std::size_t r = 0; r < boxes.size(); ++r)
                    {
                      Index3 b, e;
                      stored(boxes[r], b, e);
                      for (int kk = b[2]; kk < e[2]; ++kk)
                        for (int jj = b[1]; jj < e[1]; ++jj)
                          for (int ii = b[0]; ii < e[0]; ++ii)
                            {
                              Index3 G;
                              if (wrap({{ii, jj, kk}}, G) &&
                                  G == Index3{{i, j, k}})
                                expected += (1 + linear(G)) * (1 + double(r));
                            }
                    }
                  if (a[L.index(i, j, k)] != expected)
                    ++wrong;
                }
          const double owned_sum =
            L.dot(centring, a.data(), std::vector<double>(L.size, 1.0).data());
          double put_sum = put;
          MPI_Allreduce(MPI_IN_PLACE, &put_sum, 1, MPI_DOUBLE, MPI_SUM, comm);
          MPI_Allreduce(MPI_IN_PLACE, &wrong, 1, MPI_UNSIGNED, MPI_SUM, comm);
          if (rank == 0)
            dealii::deallog
              << c.dim << "D n = " << c.n[0] << "x" << c.n[1] << "x" << c.n[2]
              << " periodic " << c.periodic[0] << c.periodic[1] << c.periodic[2]
              << " ghost " << c.ghost
              << (centring < 0 ? " cells"
                               : std::string(" faces ") + "xyz"[centring])
              << ": wrong entries " << wrong << ", sum conserved "
              << ifed_tests::yes(owned_sum == put_sum) << std::endl;
        }
    }
}
