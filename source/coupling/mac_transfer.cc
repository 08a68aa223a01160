// ifed-heart: spreading and interpolation on the staggered grid.
#include <ifed/base/exceptions.h>
#include <ifed/coupling/mac_transfer.h>

#include <algorithm>
#include <cmath>

namespace ifed
{
  namespace coupling
  {
    namespace
    {
      /** MPI_Alltoallv of doubles, the displacements from the counts. */
      std::vector<double>
      exchange(const std::vector<double> &out, const std::vector<int> &send_counts, const std::vector<int> &recv_counts,
               const MPI_Comm comm)
      {
        const std::size_t n = send_counts.size();
        std::vector<int>  sdispl(n + 1, 0), rdispl(n + 1, 0);
        for (std::size_t r = 0; r < n; ++r)
          {
            sdispl[r + 1] = sdispl[r] + send_counts[r];
            rdispl[r + 1] = rdispl[r] + recv_counts[r];
          }
        std::vector<double> in(rdispl[n]);
        MPI_Alltoallv(out.data(), send_counts.data(), sdispl.data(), MPI_DOUBLE, in.data(), recv_counts.data(),
                      rdispl.data(), MPI_DOUBLE, comm);
        return in;
      }
    } // namespace

    template <int dim>
    MacTransfer<dim>::MacTransfer(const MacGrid &grid_, const Kernel &kernel)
      : grid(grid_)
      , delta(kernel)
      , wide(grid_.layout.with_ghost(kernel.reach()))
    {
      const auto boxes = grid.layout.boxes();
      for (unsigned int d = 0; d < dim; ++d)
        {
          for (const auto &b : boxes)
            splits[d].push_back(b[0][d]);
          std::sort(splits[d].begin(), splits[d].end());
          splits[d].erase(std::unique(splits[d].begin(), splits[d].end()), splits[d].end());
        }
      for (std::size_t r = 0; r < boxes.size(); ++r)
        {
          std::array<int, 3> coords{{0, 0, 0}};
          for (unsigned int d = 0; d < dim; ++d)
            {
              coords[d] = int(std::lower_bound(splits[d].begin(), splits[d].end(), boxes[r][0][d]) - splits[d].begin());
              require(boxes[r][1][d] - boxes[r][0][d] >= kernel.reach(),
                      "Coupling/Kernel = " + kernel.name() + ": a fluid box of " +
                        std::to_string(boxes[r][1][d] - boxes[r][0][d]) + " cells is thinner than the kernel's reach of " +
                        std::to_string(kernel.reach()) + " cells; use fewer MPI ranks or more fluid cells");
            }
          rank_of[coords] = int(r);
        }
      for (unsigned int c = 0; c < dim; ++c)
        work[c].assign(wide.size, 0.0);
      sent.resize(boxes.size());
      send_counts.resize(boxes.size());
      recv_counts.resize(boxes.size());
    }

    template <int dim>
    int
    MacTransfer<dim>::owner(Point<dim> &x) const
    {
      std::array<int, 3> coords{{0, 0, 0}};
      for (unsigned int d = 0; d < dim; ++d)
        {
          const double L = grid.layout.n[d] * grid.h;
          if (grid.layout.periodic[d])
            {
              double s = std::fmod(x[d] - grid.lower[d], L);
              if (s < 0)
                s += L;
              x[d] = grid.lower[d] + s;
            }
          int cell = int(std::floor((x[d] - grid.lower[d]) / grid.h));
          cell     = std::min(std::max(cell, 0), grid.layout.n[d] - 1);
          coords[d] = int(std::upper_bound(splits[d].begin(), splits[d].end(), cell) - splits[d].begin()) - 1;
        }
      return rank_of.at(coords);
    }

    template <int dim>
    void
    MacTransfer<dim>::stencil(const Point<dim> &x, const unsigned int c, std::array<int, 3> &first,
                              std::array<std::array<double, Kernel::max_support>, 3> &w) const
    {
      first = {{0, 0, 0}};
      for (unsigned int d = 0; d < 3; ++d)
        {
          if (d >= dim)
            {
              w[d][0] = 1;
              continue;
            }
          // grid coordinate: faces normal to c sit at integers along c and
          // at half-integers across it
          const double xi = (x[d] - grid.lower[d]) / grid.h - (d == c ? 0.0 : 0.5);
          first[d]        = delta.weights(xi, w[d].data());
        }
    }

    template <int dim>
    void
    MacTransfer<dim>::route(const std::vector<Point<dim>> &X, std::vector<Point<dim>> &moved)
    {
      const int n_ranks = int(sent.size());
      for (auto &s : sent)
        s.clear();
      std::vector<Point<dim>> wrapped(X);
      for (std::size_t q = 0; q < X.size(); ++q)
        sent[owner(wrapped[q])].push_back(q);
      for (int r = 0; r < n_ranks; ++r)
        send_counts[r] = int(sent[r].size()) * dim;
      MPI_Alltoall(send_counts.data(), 1, MPI_INT, recv_counts.data(), 1, MPI_INT, grid.layout.comm);
      const std::vector<double> in = exchange(pack(wrapped), send_counts, recv_counts, grid.layout.comm);
      moved.resize(in.size() / dim);
      for (std::size_t q = 0; q < moved.size(); ++q)
        for (unsigned int d = 0; d < dim; ++d)
          moved[q][d] = in[q * dim + d];
    }

    template <int dim>
    template <class Values>
    std::vector<double>
    MacTransfer<dim>::pack(const Values &values) const
    {
      // in the order of the last routing: by destination rank, then as sent
      std::vector<double> out;
      out.reserve(std::size_t(dim) * values.size());
      for (const auto &to_rank : sent)
        for (const std::size_t q : to_rank)
          for (unsigned int d = 0; d < dim; ++d)
            out.push_back(values[q][d]);
      return out;
    }

    template <int dim>
    void
    MacTransfer<dim>::spread(const std::vector<Point<dim>> &X, const std::vector<Tensor<1, dim>> &V,
                             std::array<std::vector<double>, 3> &f)
    {
      // the points and, in the same order, their values
      std::vector<Point<dim>> Xr;
      route(X, Xr);
      const std::vector<double> in = exchange(pack(V), send_counts, recv_counts, grid.layout.comm);

      const double                                           scale = 1.0 / std::pow(grid.h, dim);
      std::array<int, 3>                                     first;
      std::array<std::array<double, Kernel::max_support>, 3> w;
      const int                                              s  = int(delta.support());
      const int                                              sz = dim == 3 ? s : 1;
      for (unsigned int c = 0; c < dim; ++c)
        {
          std::fill(work[c].begin(), work[c].end(), 0.0);
          for (std::size_t q = 0; q < Xr.size(); ++q)
            {
              stencil(Xr[q], c, first, w);
              const double v = in[q * dim + c] * scale;
              for (int k = 0; k < sz; ++k)
                for (int j = 0; j < s; ++j)
                  {
                    const double wjk = v * w[1][j] * w[2][k];
                    double      *row = &work[c][wide.index(first[0], first[1] + j, first[2] + k)];
                    for (int i = 0; i < s; ++i)
                      row[i] += wjk * w[0][i];
                  }
            }
          wide.accumulate_ghosts(work[c]);
          fluid::Index3 b, e;
          grid.layout.owned_range(int(c), b, e);
          for (int k = b[2]; k < e[2]; ++k)
            for (int j = b[1]; j < e[1]; ++j)
              for (int i = b[0]; i < e[0]; ++i)
                f[c][grid.layout.index(i, j, k)] += work[c][wide.index(i, j, k)];
        }
    }

    template <int dim>
    void
    MacTransfer<dim>::interpolate(const std::array<std::vector<double>, 3> &u, const std::vector<Point<dim>> &X,
                                  std::vector<Tensor<1, dim>> &U)
    {
      for (unsigned int c = 0; c < dim; ++c)
        {
          std::fill(work[c].begin(), work[c].end(), 0.0);
          fluid::Index3 b, e;
          grid.layout.owned_range(int(c), b, e);
          for (int k = b[2]; k < e[2]; ++k)
            for (int j = b[1]; j < e[1]; ++j)
              for (int i = b[0]; i < e[0]; ++i)
                work[c][wide.index(i, j, k)] = u[c][grid.layout.index(i, j, k)];
          wide.exchange(work[c]);
        }
      std::vector<Point<dim>> Xr;
      route(X, Xr);
      std::vector<double>                                    values(Xr.size() * dim);
      std::array<int, 3>                                     first;
      std::array<std::array<double, Kernel::max_support>, 3> w;
      const int                                              s  = int(delta.support());
      const int                                              sz = dim == 3 ? s : 1;
      for (std::size_t q = 0; q < Xr.size(); ++q)
        for (unsigned int c = 0; c < dim; ++c)
          {
            stencil(Xr[q], c, first, w);
            double sum = 0;
            for (int k = 0; k < sz; ++k)
              for (int j = 0; j < s; ++j)
                {
                  const double *row = &work[c][wide.index(first[0], first[1] + j, first[2] + k)];
                  double        r   = 0;
                  for (int i = 0; i < s; ++i)
                    r += row[i] * w[0][i];
                  sum += r * w[1][j] * w[2][k];
                }
            values[q * dim + c] = sum;
          }
      // back to the ranks that asked, in the order they sent
      const std::vector<double> in = exchange(values, recv_counts, send_counts, grid.layout.comm);
      U.resize(X.size());
      std::size_t m = 0;
      for (const auto &to_rank : sent)
        for (const std::size_t q : to_rank)
          for (unsigned int d = 0; d < dim; ++d)
            U[q][d] = in[m++];
    }

    template <int dim>
    long long
    MacTransfer<dim>::first_point_off_limits(const std::vector<Point<dim>> &X, double &distance_in_cells) const
    {
      // the whole stencil of every component inside the domain: half the
      // support plus the half-cell stagger plus the cell a point may sit in
      const double limit = 0.5 * delta.support() + 1.0;
      long long    bad   = -1;
      double       dist  = 0;
      for (std::size_t q = 0; q < X.size() && bad < 0; ++q)
        for (unsigned int d = 0; d < dim; ++d)
          {
            if (grid.layout.periodic[d])
              continue;
            const double lo = (X[q][d] - grid.lower[d]) / grid.h;
            const double hi = grid.layout.n[d] - lo;
            const double m  = std::min(lo, hi);
            if (!(m >= limit))
              {
                bad  = (long long)q;
                dist = m;
                break;
              }
          }
      // the lowest rank with a bad point reports it
      int rank = 0;
      MPI_Comm_rank(grid.layout.comm, &rank);
      int reporter = bad >= 0 ? rank : std::numeric_limits<int>::max();
      MPI_Allreduce(MPI_IN_PLACE, &reporter, 1, MPI_INT, MPI_MIN, grid.layout.comm);
      if (reporter == std::numeric_limits<int>::max())
        return -1;
      double data[2] = {double(bad), dist};
      MPI_Bcast(data, 2, MPI_DOUBLE, reporter, grid.layout.comm);
      distance_in_cells = data[1];
      return (long long)data[0];
    }

    template class MacTransfer<2>;
    template class MacTransfer<3>;
  } // namespace coupling
} // namespace ifed
