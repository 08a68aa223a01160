// ifed-heart: Cartesian layout, box decomposition and ghost exchange.
#include <ifed/base/exceptions.h>
#include <ifed/fluid/grid.h>

#include <algorithm>
#include <cstring>
#include <string>

namespace ifed
{
  namespace fluid
  {
    double        Layout::exchange_seconds = 0;
    unsigned long Layout::message_rounds   = 0;

    Layout::Layout(MPI_Comm                                 comm_,
                   unsigned int                             dim_,
                   const Index3                            &n_,
                   const std::array<bool, 3>               &periodic_,
                   const Index3                            &begin_,
                   const Index3                            &end_,
                   int                                      ghost_,
                   const std::array<std::array<int, 2>, 3> &neighbours_)
        : comm(comm_)
        , dim(dim_)
        , n(n_)
        , periodic(periodic_)
        , begin(begin_)
        , end(end_)
        , ghost(ghost_)
        , neighbours(neighbours_)
    {
      int size_of_comm = 1;
      MPI_Comm_size(comm, &size_of_comm);
      MPI_Comm_rank(comm, &rank);
      distributed = size_of_comm > 1;
      for (unsigned int d = 0; d < 3; ++d)
        {
          gw[d]  = d < dim ? ghost : 0;
          lo[d]  = begin[d] - gw[d];
          ext[d] = end[d] - begin[d] + 2 * gw[d];
        }
      stride = {{1, std::size_t(ext[0]), std::size_t(ext[0]) * ext[1]}};
      size   = std::size_t(ext[0]) * ext[1] * ext[2];
    }

    Layout
    Layout::replicated(unsigned int               dim,
                       const Index3              &n,
                       const std::array<bool, 3> &periodic,
                       int                        ghost)
    {
      std::array<std::array<int, 2>, 3> nb;
      for (unsigned int d = 0; d < 3; ++d)
        nb[d] = (d < dim && periodic[d])
                  ? std::array<int, 2>{{0, 0}}
                  : std::array<int, 2>{{MPI_PROC_NULL, MPI_PROC_NULL}};
      return Layout(MPI_COMM_SELF, dim, n, periodic, {{0, 0, 0}}, n, ghost, nb);
    }

    Layout
    Layout::coarsened(int new_ghost) const
    {
      Index3 cn = n, cb = begin, ce = end;
      for (unsigned int d = 0; d < dim; ++d)
        {
          cn[d] = n[d] / 2;
          cb[d] = begin[d] / 2;
          ce[d] = end[d] / 2;
        }
      return Layout(comm, dim, cn, periodic, cb, ce, new_ghost, neighbours);
    }

    void
    Layout::owned_range(const int c, Index3 &b, Index3 &e) const
    {
      b = begin;
      e = end;
      if (c >= 0 && upper_boundary(c))
        e[c] += 1;
    }

    template <typename Number>
    void
    Layout::exchange(Number *data, const int width) const
    {
      const double t0 = MPI_Wtime();
      for (unsigned int d = 0; d < dim; ++d)
        exchange_direction(data, d, width);
      exchange_seconds += MPI_Wtime() - t0;
    }

    template <typename Number>
    void
    Layout::exchange_along(Number            *data,
                           const unsigned int d,
                           const int          width) const
    {
      const double t0 = MPI_Wtime();
      exchange_direction(data, d, width);
      exchange_seconds += MPI_Wtime() - t0;
    }

    template <typename Number>
    bool
    Layout::start_exchange(Number                      *data,
                           const int                    width,
                           const std::function<void()> &before_sending,
                           const int                    last_width) const
    {
      const double       t0   = MPI_Wtime();
      const unsigned int last = dim - 1;
      for (unsigned int d = 0; d < last; ++d)
        exchange_direction(data, d, width);
      const auto &nb   = neighbours[last];
      const bool  self = (nb[0] == rank && nb[1] == rank);
      if ((nb[0] == MPI_PROC_NULL && nb[1] == MPI_PROC_NULL) || self)
        {
          exchange_direction(data, last, last_width >= 0 ? last_width : width);
          exchange_seconds += MPI_Wtime() - t0;
          before_sending();
          return false;
        }
      exchange_seconds += MPI_Wtime() - t0;
      before_sending();
      const double t1 = MPI_Wtime();
      // The slowest direction: owned slabs are contiguous and sent in
      // place; ghosts are received into buffers (the caller may write the
      // ghost bands of the other directions meanwhile).
      const int         w     = last_width >= 0 ? last_width : width;
      const int         g     = w < 0 ? gw[last] : std::min(w, gw[last]);
      const std::size_t plane = stride[last];
      const std::size_t count = std::size_t(g) * plane;
      pending_width           = g;
      n_pending               = 0;
      ++message_rounds;
      pending_done = false;
      for (int dir = 0; dir < 2; ++dir)
        {
          const int from = nb[dir == 0 ? 1 : 0];
          if (from == MPI_PROC_NULL)
            continue;
          MPI_Irecv(buffer_of<Number>(recv_buffer[dir], count),
                    int(count),
                    mpi_datatype(data),
                    from,
                    17 + dir,
                    comm,
                    &pending[n_pending++]);
        }
      for (int dir = 0; dir < 2; ++dir)
        {
          const int to = nb[dir == 0 ? 0 : 1];
          if (to == MPI_PROC_NULL)
            continue;
          const int s0 = dir == 0 ? begin[last] : end[last] - g;
          MPI_Isend(data + std::size_t(s0 - lo[last]) * plane,
                    int(count),
                    mpi_datatype(data),
                    to,
                    17 + dir,
                    comm,
                    &pending[n_pending++]);
        }
      exchange_seconds += MPI_Wtime() - t1;
      return true;
    }

    void
    Layout::progress_exchange() const
    {
      if (n_pending == 0 || pending_done)
        return;
      int done = 0;
      MPI_Testall(n_pending, pending, &done, MPI_STATUSES_IGNORE);
      pending_done = done != 0;
    }

    template <typename Number>
    void
    Layout::finish_exchange(Number *data) const
    {
      const double t0 = MPI_Wtime();
      if (!pending_done)
        MPI_Waitall(n_pending, pending, MPI_STATUSES_IGNORE);
      n_pending                = 0;
      pending_done             = false;
      const unsigned int last  = dim - 1;
      const int          g     = pending_width;
      const std::size_t  plane = stride[last];
      for (int dir = 0; dir < 2; ++dir)
        if (neighbours[last][dir == 0 ? 1 : 0] != MPI_PROC_NULL)
          {
            const int s0 = dir == 0 ? end[last] : begin[last] - g;
            std::memcpy(data + std::size_t(s0 - lo[last]) * plane,
                        recv_buffer[dir].data(),
                        std::size_t(g) * plane * sizeof(Number));
          }
      exchange_seconds += MPI_Wtime() - t0;
    }

    template <typename Number>
    void
    Layout::pack_slab(const Number *data,
                      const Index3 &sa,
                      const Index3 &sb,
                      Number       *buffer) const
    {
      std::size_t m = 0;
      for (int k = sa[2]; k < sb[2]; ++k)
        for (int j = sa[1]; j < sb[1]; ++j)
          {
            const std::size_t len = sb[0] - sa[0];
            std::memcpy(&buffer[m],
                        data + index(sa[0], j, k),
                        len * sizeof(Number));
            m += len;
          }
    }

    template <typename Number>
    void
    Layout::unpack_slab(Number       *data,
                        const Index3 &sa,
                        const Index3 &sb,
                        const Number *buffer) const
    {
      std::size_t m = 0;
      for (int k = sa[2]; k < sb[2]; ++k)
        for (int j = sa[1]; j < sb[1]; ++j)
          {
            const std::size_t len = sb[0] - sa[0];
            std::memcpy(data + index(sa[0], j, k),
                        &buffer[m],
                        len * sizeof(Number));
            m += len;
          }
    }

    template <typename Number, typename Slab>
    void
    Layout::copy_periodic_slabs(Number            *data,
                                const unsigned int d,
                                const int          g,
                                const Slab        &slab) const
    {
      Index3 sa, sb;
      // periodic onto itself: copy the owned slabs into the ghost bands
      const std::ptrdiff_t shift =
        std::ptrdiff_t(end[d] - begin[d]) * std::ptrdiff_t(stride[d]);
      if (d == 0)
        {
          // the g entries at both ends of every row, in one pass
          // over the rows (a memmove call per g entries costs more
          // than the copy)
          for (int k = lo[2]; k < lo[2] + ext[2]; ++k)
            for (int j = lo[1]; j < lo[1] + ext[1]; ++j)
              {
                Number *upper = data + index(end[0], j, k),
                       *lower = data + index(begin[0] - g, j, k);
                for (int m = 0; m < g; ++m)
                  {
                    upper[m] = upper[m - shift];
                    lower[m] = lower[m + shift];
                  }
              }
          return;
        }
      for (int dir = 0; dir < 2; ++dir)
        {
          slab(dir == 0 ? end[d] : begin[d] - g, sa, sb); // destination
          const std::ptrdiff_t from = dir == 0 ? -shift : shift;
          for (int k = sa[2]; k < sb[2]; ++k)
            for (int j = sa[1]; j < sb[1]; ++j)
              {
                Number *dst = data + index(sa[0], j, k);
                std::memmove(dst,
                             dst + from,
                             std::size_t(sb[0] - sa[0]) * sizeof(Number));
              }
        }
    }

    template <typename Number, typename Slab>
    void
    Layout::exchange_slabs(Number            *data,
                           const unsigned int d,
                           const int          g,
                           const std::size_t  count,
                           const Slab        &slab) const
    {
      Index3 sa, sb;
      // Both directions at once: the lower owned slab goes down and the
      // upper ghost band comes from above (dir 0), and the reverse (dir
      // 1). A slab across the slowest direction is one contiguous block
      // of the array and is sent from and received into place; the
      // others go through buffers.
      ++message_rounds;
      const bool  contiguous = (d == dim - 1);
      MPI_Request requests[4];
      int         n_requests = 0;
      for (int dir = 0; dir < 2; ++dir)
        {
          const int from = neighbours[d][dir == 0 ? 1 : 0];
          if (from == MPI_PROC_NULL)
            continue;
          slab(dir == 0 ? end[d] : begin[d] - g, sa, sb);
          Number *target = data + index(sa[0], sa[1], sa[2]);
          if (!contiguous)
            target = buffer_of<Number>(recv_buffer[dir], count);
          MPI_Irecv(target,
                    int(count),
                    mpi_datatype(data),
                    from,
                    17 + dir,
                    comm,
                    &requests[n_requests++]);
        }
      for (int dir = 0; dir < 2; ++dir)
        {
          const int to = neighbours[d][dir == 0 ? 0 : 1];
          if (to == MPI_PROC_NULL)
            continue;
          slab(dir == 0 ? begin[d] : end[d] - g, sa, sb);
          const Number *source = data + index(sa[0], sa[1], sa[2]);
          if (!contiguous)
            {
              Number *buffer = buffer_of<Number>(send_buffer[dir], count);
              pack_slab(data, sa, sb, buffer);
              source = buffer;
            }
          MPI_Isend(source,
                    int(count),
                    mpi_datatype(data),
                    to,
                    17 + dir,
                    comm,
                    &requests[n_requests++]);
        }
      MPI_Waitall(n_requests, requests, MPI_STATUSES_IGNORE);
      if (!contiguous)
        for (int dir = 0; dir < 2; ++dir)
          if (neighbours[d][dir == 0 ? 1 : 0] != MPI_PROC_NULL)
            {
              slab(dir == 0 ? end[d] : begin[d] - g, sa, sb);
              unpack_slab(data,
                          sa,
                          sb,
                          reinterpret_cast<const Number *>(
                            recv_buffer[dir].data()));
            }
    }

    template <typename Number>
    void
    Layout::exchange_direction(Number            *data,
                               const unsigned int d,
                               const int          width) const
    {
      {
        if (neighbours[d][0] == MPI_PROC_NULL &&
            neighbours[d][1] == MPI_PROC_NULL)
          return;
        // Slab [s0, s0 + g) in direction d, full stored extent elsewhere.
        Index3 a = lo, b;
        for (unsigned int e = 0; e < 3; ++e)
          b[e] = lo[e] + ext[e];
        const int g    = width < 0 ? gw[d] : std::min(width, gw[d]);
        auto      slab = [&](const int s0, Index3 &sa, Index3 &sb) {
          sa    = a;
          sb    = b;
          sa[d] = s0;
          sb[d] = s0 + g;
        };
        const std::size_t count = std::size_t(g) * (d == 0 ? 1 : ext[0]) *
                                  (d == 1 ? 1 : ext[1]) * (d == 2 ? 1 : ext[2]);
        if (neighbours[d][0] == rank && neighbours[d][1] == rank)
          {
            copy_periodic_slabs(data, d, g, slab);
            return;
          }
        exchange_slabs(data, d, g, count, slab);
      }
    }

    template <typename Number>
    double
    Layout::local_dot(const int c, const Number *x, const Number *y) const
    {
      Index3 b, e;
      owned_range(c, b, e);
      double s = 0;
      for (int k = b[2]; k < e[2]; ++k)
        for (int j = b[1]; j < e[1]; ++j)
          {
            const std::size_t i0  = index(b[0], j, k);
            const int         len = e[0] - b[0];
            for (int i = 0; i < len; ++i)
              s += double(x[i0 + i]) * double(y[i0 + i]);
          }
      return s;
    }

    template <typename Number>
    double
    Layout::dot(const int c, const Number *x, const Number *y) const
    {
      double s = local_dot(c, x, y);
      if (distributed)
        MPI_Allreduce(MPI_IN_PLACE, &s, 1, MPI_DOUBLE, MPI_SUM, comm);
      return s;
    }

    void
    Layout::accumulate_ghosts(double *data) const
    {
      const double t0 = MPI_Wtime();
      // The reverse of exchange(): directions in the opposite order, so that
      // a value in a corner ghost reaches its owner through the ranks that
      // own the edge and face ghosts in between.
      for (int d = int(dim) - 1; d >= 0; --d)
        {
          const auto &nb = neighbours[d];
          if (nb[0] == MPI_PROC_NULL && nb[1] == MPI_PROC_NULL)
            continue;
          const int g = gw[d];
          Index3    a = lo, b;
          for (unsigned int e = 0; e < 3; ++e)
            b[e] = lo[e] + ext[e];
          // slab [s0, s0 + g) in direction d, the whole stored extent in the
          // others
          const auto for_slab = [&](const int s0, const auto &action) {
            Index3 sa = a, sb = b;
            sa[d]         = s0;
            sb[d]         = s0 + g;
            std::size_t m = 0;
            for (int k = sa[2]; k < sb[2]; ++k)
              for (int j = sa[1]; j < sb[1]; ++j)
                for (int i = sa[0]; i < sb[0]; ++i, ++m)
                  action(data[index(i, j, k)], m);
          };
          const std::size_t count =
            std::size_t(g) * (size / std::size_t(ext[d]));
          // dir 0: the lower ghost band belongs to the rank below, whose
          // upper owned band receives it; dir 1: the reverse.
          std::array<std::vector<double>, 2> out, in;
          for (int dir = 0; dir < 2; ++dir)
            {
              out[dir].resize(nb[dir] == MPI_PROC_NULL ? 0 : count);
              in[dir].resize(nb[dir == 0 ? 1 : 0] == MPI_PROC_NULL ? 0 : count);
              if (!out[dir].empty())
                for_slab(dir == 0 ? begin[d] - g : end[d],
                         [&](double &v, std::size_t m) {
                           out[dir][m] = v;
                           v           = 0;
                         });
            }
          if (nb[0] == rank && nb[1] == rank)
            std::swap(in, out); // periodic onto itself
          else
            {
              ++message_rounds;
              MPI_Request requests[4];
              int         n_requests = 0;
              for (int dir = 0; dir < 2; ++dir)
                {
                  if (!in[dir].empty())
                    MPI_Irecv(in[dir].data(),
                              int(count),
                              MPI_DOUBLE,
                              nb[dir == 0 ? 1 : 0],
                              29 + dir,
                              comm,
                              &requests[n_requests++]);
                  if (!out[dir].empty())
                    MPI_Isend(out[dir].data(),
                              int(count),
                              MPI_DOUBLE,
                              nb[dir],
                              29 + dir,
                              comm,
                              &requests[n_requests++]);
                }
              MPI_Waitall(n_requests, requests, MPI_STATUSES_IGNORE);
            }
          for (int dir = 0; dir < 2; ++dir)
            if (!in[dir].empty())
              for_slab(dir == 0 ? end[d] - g : begin[d],
                       [&](double &v, std::size_t m) { v += in[dir][m]; });
        }
      exchange_seconds += MPI_Wtime() - t0;
    }

    std::vector<std::array<Index3, 2>>
    Layout::boxes() const
    {
      int n_ranks = 1;
      MPI_Comm_size(comm, &n_ranks);
      std::vector<int> mine(6), all(6 * std::size_t(n_ranks));
      for (unsigned int d = 0; d < 3; ++d)
        {
          mine[d]     = begin[d];
          mine[3 + d] = end[d];
        }
      MPI_Allgather(mine.data(), 6, MPI_INT, all.data(), 6, MPI_INT, comm);
      std::vector<std::array<Index3, 2>> result(n_ranks);
      for (int r = 0; r < n_ranks; ++r)
        for (unsigned int d = 0; d < 3; ++d)
          {
            result[r][0][d] = all[6 * r + d];
            result[r][1][d] = all[6 * r + 3 + d];
          }
      return result;
    }

    Layout
    Layout::with_ghost(const int new_ghost) const
    {
      return Layout(comm, dim, n, periodic, begin, end, new_ghost, neighbours);
    }

    // The two precisions of the fluid's arrays.
#define IFED_LAYOUT_INSTANTIATE(Number)                                         \
  template void Layout::exchange<Number>(Number *, int) const;                  \
  template void Layout::exchange_along<Number>(Number *, unsigned int, int)     \
    const;                                                                      \
  template bool   Layout::start_exchange<Number>(Number *,                      \
                                               int,                           \
                                               const std::function<void()> &, \
                                               int) const;                    \
  template void   Layout::finish_exchange<Number>(Number *) const;              \
  template double Layout::local_dot<Number>(int,                                \
                                            const Number *,                     \
                                            const Number *) const;              \
  template double Layout::dot<Number>(int, const Number *, const Number *)      \
    const;
    IFED_LAYOUT_INSTANTIATE(double)
    IFED_LAYOUT_INSTANTIATE(float)
#undef IFED_LAYOUT_INSTANTIATE

    Layout
    decompose(MPI_Comm                   comm,
              unsigned int               dim,
              const Index3              &n,
              const std::array<bool, 3> &periodic,
              int                        ghost)
    {
      int n_ranks = 1, world_rank = 0;
      MPI_Comm_size(comm, &n_ranks);
      MPI_Comm_rank(comm, &world_rank);
      int dims[3] = {0, 0, 0};
      // Prefer splitting the longest direction first: MPI_Dims_create gives
      // non-increasing factors, which we assign to directions by size.
      MPI_Dims_create(n_ranks, int(dim), dims);
      std::array<int, 3> order{{0, 1, 2}};
      // largest factor to the largest direction; among equal sizes to the
      // slowest-varying one (z in 3D, y in 2D), whose ghost slabs are
      // contiguous in memory
      for (unsigned int a = 0; a < dim; ++a)
        order[a] = dim - 1 - a;
      for (unsigned int a = 0; a < dim; ++a)
        for (unsigned int b = a + 1; b < dim; ++b)
          if (n[order[b]] > n[order[a]])
            std::swap(order[a], order[b]);
      int p[3] = {1, 1, 1};
      for (unsigned int q = 0; q < dim; ++q)
        p[order[q]] = dims[q];
      int      periods[3] = {periodic[0], periodic[1], periodic[2]};
      MPI_Comm cart;
      MPI_Cart_create(comm, int(dim), p, periods, 0, &cart);
      int rank = 0, coords[3] = {0, 0, 0};
      MPI_Comm_rank(cart, &rank);
      MPI_Cart_coords(cart, rank, int(dim), coords);

      Index3                            b{{0, 0, 0}}, e{{1, 1, 1}};
      std::array<std::array<int, 2>, 3> nb;
      for (unsigned int d = 0; d < 3; ++d)
        nb[d] = {{MPI_PROC_NULL, MPI_PROC_NULL}};
      for (unsigned int d = 0; d < dim; ++d)
        {
          // units of 2^L cells, L as large as keeps >= 1 unit per rank part
          // at least 4 units per rank where possible, so that the parts
          // differ by at most a quarter (powers of two on 3 ranks: 6:5:5)
          int unit = 1;
          while (n[d] % (2 * unit) == 0 && n[d] / (2 * unit) >= 4 * p[d])
            unit *= 2;
          const int units = n[d] / unit;
          require(units >= p[d],
                  "Fluid/Cells: " + std::to_string(n[d]) +
                    " cells in direction " + std::to_string(d) +
                    " cannot be split over " + std::to_string(p[d]) + " ranks");
          const int q = units / p[d], r = units % p[d];
          b[d] = unit * (coords[d] * q + std::min(coords[d], r));
          e[d] = b[d] + unit * (q + (coords[d] < r ? 1 : 0));
          int lower, upper;
          MPI_Cart_shift(cart, int(d), 1, &lower, &upper);
          nb[d]    = {{lower, upper}};
          int thin = (e[d] - b[d] < ghost) ? 1 : 0;
          MPI_Allreduce(MPI_IN_PLACE, &thin, 1, MPI_INT, MPI_MAX, comm);
          require(thin == 0,
                  "Fluid/Cells: with " + std::to_string(n_ranks) +
                    " MPI ranks a box is thinner than " + "the ghost width (" +
                    std::to_string(ghost) + " cells) in direction " +
                    std::to_string(d) + "; use more cells or fewer ranks");
        }
      (void)world_rank;
      return Layout(cart, dim, n, periodic, b, e, ghost, nb);
    }
  } // namespace fluid
} // namespace ifed
