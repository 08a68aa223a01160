// ifed-heart: spreading and interpolation on the staggered grid.
#include <ifed/base/exceptions.h>
#include <ifed/base/vector_clones.h>
#include <ifed/coupling/mac_transfer.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <type_traits>

namespace ifed
{
  namespace coupling
  {
    namespace
    {
      /** MPI_Alltoallv of doubles, the displacements from the counts. */
      std::vector<double>
      exchange(const std::vector<double> &out,
               const std::vector<int>    &send_counts,
               const std::vector<int>    &recv_counts,
               const MPI_Comm             comm)
      {
        const std::size_t n = send_counts.size();
        std::vector<int>  sdispl(n + 1, 0), rdispl(n + 1, 0);
        for (std::size_t r = 0; r < n; ++r)
          {
            sdispl[r + 1] = sdispl[r] + send_counts[r];
            rdispl[r + 1] = rdispl[r] + recv_counts[r];
          }
        std::vector<double> in(rdispl[n]);
        MPI_Alltoallv(out.data(),
                      send_counts.data(),
                      sdispl.data(),
                      MPI_DOUBLE,
                      in.data(),
                      recv_counts.data(),
                      rdispl.data(),
                      MPI_DOUBLE,
                      comm);
        return in;
      }

      int
      n_ranks_of(const MPI_Comm comm)
      {
        int n = 1;
        MPI_Comm_size(comm, &n);
        return n;
      }
    } // namespace

    template <int dim>
    MacTransfer<dim>::MacTransfer(const MacGrid &grid_,
                                  const Kernel  &kernel,
                                  const int      reach)
        : grid(grid_)
        , delta(kernel)
        , wide(grid_.layout.with_ghost(reach < 0 ? kernel.reach() : reach))
        , local_only(n_ranks_of(grid_.layout.comm) == 1)
    {
      AssertThrow(wide.ghost >= kernel.reach(), dealii::ExcInternalError());
      const bool any_contact =
        std::find(grid.contact.begin(), grid.contact.end(), true) !=
        grid.contact.end();
      require(!any_contact || grid.layout.ghost >= kernel.reach(),
              "Coupling/Wall contact with kernel " + kernel.name() +
                " needs Fluid/Ghost width >= " +
                std::to_string(kernel.reach()) +
                " (the fluid's velocity beyond the wall)");
      const auto boxes = grid.layout.boxes();
      std::array<std::vector<int>, 3>
        splits; // the boxes' lower ends per direction
      for (unsigned int d = 0; d < dim; ++d)
        {
          for (const auto &b : boxes)
            splits[d].push_back(b[0][d]);
          std::sort(splits[d].begin(), splits[d].end());
          splits[d].erase(std::unique(splits[d].begin(), splits[d].end()),
                          splits[d].end());
          n_boxes[d] = int(splits[d].size());
          box_of_cell[d].resize(grid.layout.n[d]);
          for (int i = 0; i < grid.layout.n[d]; ++i)
            box_of_cell[d][i] =
              int(std::upper_bound(splits[d].begin(), splits[d].end(), i) -
                  splits[d].begin()) -
              1;
        }
      rank_of.assign(std::size_t(n_boxes[0]) * n_boxes[1] * n_boxes[2], -1);
      for (std::size_t r = 0; r < boxes.size(); ++r)
        {
          std::array<int, 3> coords{{0, 0, 0}};
          for (unsigned int d = 0; d < dim; ++d)
            {
              coords[d] = box_of_cell[d][boxes[r][0][d]];
              require(boxes[r][1][d] - boxes[r][0][d] >= wide.ghost,
                      "Coupling/Kernel = " + kernel.name() +
                        ": a fluid box of " +
                        std::to_string(boxes[r][1][d] - boxes[r][0][d]) +
                        " cells is thinner than the kernel's reach of " +
                        std::to_string(wide.ghost) +
                        " cells (the widest of the parts' kernels); use "
                        "fewer MPI ranks or more fluid cells");
            }
          rank_of[(std::size_t(coords[2]) * n_boxes[1] + coords[1]) *
                    n_boxes[0] +
                  coords[0]] = int(r);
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
      const double       inverse_h = 1.0 / grid.h;
      for (unsigned int d = 0; d < dim; ++d)
        {
          double s = (x[d] - grid.lower[d]) * inverse_h; // in cells
          if (grid.layout.periodic[d] && !(s >= 0 && s < grid.layout.n[d]))
            {
              const double L = grid.layout.n[d] * grid.h;
              double       w = std::fmod(x[d] - grid.lower[d], L);
              if (w < 0)
                w += L;
              x[d] = grid.lower[d] + w;
              s    = w * inverse_h;
            }
          if (rank_of.size() == 1)
            continue;
          // (clamped below, so truncation towards zero is enough)
          const int cell = std::min(std::max(int(s), 0), grid.layout.n[d] - 1);
          coords[d]      = box_of_cell[d][cell];
        }
      return rank_of[(std::size_t(coords[2]) * n_boxes[1] + coords[1]) *
                       n_boxes[0] +
                     coords[0]];
    }

    template <int dim>
    void
    MacTransfer<dim>::route(const std::vector<Point<dim>> &X,
                            std::vector<Point<dim>>       &moved)
    {
      moved = X;
      if (local_only)
        {
          // every point stays, in its order (wrapped into a periodic box)
          bool periodic = false;
          for (unsigned int d = 0; d < dim; ++d)
            periodic = periodic || grid.layout.periodic[d];
          if (periodic)
            for (auto &x : moved)
              owner(x);
          n_sent = n_received = X.size();
          return;
        }
      const int n_ranks = int(sent.size());
      for (auto &s : sent)
        s.clear();
      for (std::size_t q = 0; q < X.size(); ++q)
        sent[owner(moved[q])].push_back(q);
      for (int r = 0; r < n_ranks; ++r)
        send_counts[r] = int(sent[r].size()) * dim;
      MPI_Alltoall(send_counts.data(),
                   1,
                   MPI_INT,
                   recv_counts.data(),
                   1,
                   MPI_INT,
                   grid.layout.comm);
      const std::vector<double> in =
        exchange(pack(moved), send_counts, recv_counts, grid.layout.comm);
      n_sent     = X.size();
      n_received = in.size() / dim;
      moved.resize(n_received);
      for (std::size_t q = 0; q < n_received; ++q)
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

    namespace
    {
      /** xi_q = (X_q[d] - lower) / h - shift: grid coordinates along d. */
      template <int dim>
      IFED_VECTOR_CLONES void
      grid_coordinates(const std::size_t  n,
                       const Point<dim>  *X,
                       const unsigned int d,
                       const double       lower,
                       const double       h,
                       const double       shift,
                       double            *xi)
      {
        for (std::size_t q = 0; q < n; ++q)
          xi[q] = (X[q][d] - lower) / h - shift;
      }

      /** The index i - lo_0 + (j - lo_1) s_1 + (k - lo_2) s_2 of each point's
       * first entry. */
      IFED_VECTOR_CLONES void
      first_entries(const std::size_t   n,
                    const int          *i,
                    const int          *j,
                    const int          *k,
                    const fluid::Index3 lo,
                    const std::size_t   s1,
                    const std::size_t   s2,
                    std::size_t        *first)
      {
        for (std::size_t q = 0; q < n; ++q)
          first[q] = std::size_t(i[q] - lo[0]) +
                     (j ? std::size_t(j[q] - lo[1]) * s1 : 0) +
                     (k ? std::size_t(k[q] - lo[2]) * s2 : 0);
      }
    } // namespace

    template <int dim>
    void
    MacTransfer<dim>::prepare(const std::vector<Point<dim>> &X)
    {
      // the scratch arrays are members, so that a step allocates nothing
      std::vector<Point<dim>> &Xr = routed_points;
      route(X, Xr);
      const unsigned int   s  = delta.support();
      std::vector<double> &xi = grid_coordinate;
      xi.resize(n_received);
      auto &first = first_index;
      for (unsigned int d = 0; d < dim; ++d)
        for (unsigned int shifted = 0; shifted < 2; ++shifted)
          {
            // grid coordinate: faces normal to d sit at integers along d,
            // the others at half-integers
            grid_coordinates<dim>(n_received,
                                  Xr.data(),
                                  d,
                                  grid.lower[d],
                                  grid.h,
                                  shifted ? 0.5 : 0.0,
                                  xi.data());
            first[d][shifted].resize(n_received);
            weights_along[d][shifted].resize(n_received * s);
            delta.weights(n_received,
                          xi.data(),
                          first[d][shifted].data(),
                          weights_along[d][shifted].data());
          }
      for (unsigned int c = 0; c < dim; ++c)
        {
          const int *i = first[0][c != 0].data(),
                    *j = dim > 1 ? first[1][c != 1].data() : nullptr,
                    *k = dim > 2 ? first[2][c != 2].data() : nullptr;
          first_entry[c].resize(n_received);
          first_entries(n_received,
                        i,
                        j,
                        k,
                        wide.lo,
                        wide.stride[1],
                        wide.stride[2],
                        first_entry[c].data());
        }
    }

    namespace
    {
      /**
       * The tensor-product stencils of n points of one component, support S
       * known at compile time (the loops unroll): add v_q w(q) into @p data
       * (spread) or return sum w(q) data (interpolate), with the weights of
       * point q along x, y, z at wx + q S, wy + q S, wz + q S and its first
       * entry first[q].
       */
#if defined(__GNUC__)
      /** Four doubles in one vector (GCC's vector extension: one AVX2 register,
       * or two SSE2 ones). */
      typedef double four_doubles __attribute__((vector_size(32)));
      inline four_doubles
      load_four(const double *p)
      {
        four_doubles v;
        std::memcpy(&v, p, sizeof(v));
        return v;
      }
      inline void
      store_four(double *p, const four_doubles v)
      {
        std::memcpy(p, &v, sizeof(v));
      }
      constexpr bool have_four_doubles = true;
#else
      constexpr bool have_four_doubles = false;
#endif

      template <int dim, int S>
      IFED_VECTOR_CLONES void
      spread_points(const std::size_t  n,
                    const std::size_t *first,
                    const double      *wx,
                    const double      *wy,
                    const double      *wz,
                    const double      *v,
                    const double       scale,
                    const std::size_t  sy,
                    const std::size_t  sz,
                    double            *data)
      {
        for (std::size_t q = 0; q < n;
             ++q, wx += S, wy += S, wz += (dim == 3 ? S : 0))
          {
            double      *base = data + first[q];
            const double vq   = v[q * dim] * scale;
            for (int k = 0; k < (dim == 3 ? S : 1); ++k)
              for (int j = 0; j < S; ++j)
                {
                  double      *row = base + j * sy + k * sz;
                  const double vw  = vq * wy[j] * (dim == 3 ? wz[k] : 1.0);
#if defined(__GNUC__)
                  if constexpr (S == 4 && have_four_doubles)
                    store_four(row, load_four(row) + vw * load_four(wx));
                  else
#endif
                    for (int i = 0; i < S; ++i)
                      row[i] += vw * wx[i];
                }
          }
      }

      template <int dim, int S>
      IFED_VECTOR_CLONES void
      interpolate_points(const std::size_t  n,
                         const std::size_t *first,
                         const double      *wx,
                         const double      *wy,
                         const double      *wz,
                         const double      *data,
                         const std::size_t  sy,
                         const std::size_t  sz,
                         double            *values)
      {
        for (std::size_t q = 0; q < n;
             ++q, wx += S, wy += S, wz += (dim == 3 ? S : 0))
          {
            // the rows weighted across x first (S independent sums, one
            // vector), then their sum weighted along x
            const double *base       = data + first[q];
            double        row_sum[S] = {};
#if defined(__GNUC__)
            if constexpr (S == 4 && have_four_doubles)
              {
                four_doubles sum = {0, 0, 0, 0};
                for (int k = 0; k < (dim == 3 ? S : 1); ++k)
                  for (int j = 0; j < S; ++j)
                    sum += (wy[j] * (dim == 3 ? wz[k] : 1.0)) *
                           load_four(base + j * sy + k * sz);
                store_four(row_sum, sum);
              }
            else
#endif
              for (int k = 0; k < (dim == 3 ? S : 1); ++k)
                for (int j = 0; j < S; ++j)
                  {
                    const double *row = base + j * sy + k * sz;
                    const double  w   = wy[j] * (dim == 3 ? wz[k] : 1.0);
                    for (int i = 0; i < S; ++i)
                      row_sum[i] += w * row[i];
                  }
            double sum = 0;
            for (int i = 0; i < S; ++i)
              sum += row_sum[i] * wx[i];
            values[q * dim] = sum;
          }
      }

      /** f<S>() for the support of the kernels (2, 3, 4, 6). */
      template <class F>
      void
      with_support(const unsigned int s, const F &f)
      {
        switch (s)
          {
            case 2:
              return f(std::integral_constant<int, 2>());
            case 3:
              return f(std::integral_constant<int, 3>());
            case 4:
              return f(std::integral_constant<int, 4>());
            default:
              return f(std::integral_constant<int, 6>());
          }
      }
    } // namespace

    void
    add_spread_to_grid(const fluid::Layout                &wide,
                       const fluid::Layout                &layout,
                       const unsigned int                  dim,
                       std::array<std::vector<double>, 3> &w,
                       std::array<std::vector<double>, 3> &f)
    {
      for (unsigned int c = 0; c < dim; ++c)
        {
          wide.accumulate_ghosts(w[c]);
          fluid::Index3 b, e;
          layout.owned_range(int(c), b, e);
          for (int k = b[2]; k < e[2]; ++k)
            for (int j = b[1]; j < e[1]; ++j)
              for (int i = b[0]; i < e[0]; ++i)
                f[c][layout.index(i, j, k)] += w[c][wide.index(i, j, k)];
        }
    }

    template <int dim>
    void
    MacTransfer<dim>::spread(const std::vector<Tensor<1, dim>>  &V,
                             std::array<std::vector<double>, 3> &f)
    {
      for (unsigned int c = 0; c < dim; ++c)
        std::fill(work[c].begin(), work[c].end(), 0.0);
      spread_into_wide(V, work);
      add_spread_to_grid(wide, grid.layout, dim, work, f);
    }

    template <int dim>
    void
    MacTransfer<dim>::spread_into_wide(const std::vector<Tensor<1, dim>>  &V,
                                       std::array<std::vector<double>, 3> &w)
    {
      static_assert(sizeof(Tensor<1, dim>) == dim * sizeof(double),
                    "a Tensor<1, dim> is dim doubles");
      // one rank: the values in the points' own order; else as routed here
      std::vector<double> in;
      if (!local_only)
        in = exchange(pack(V), send_counts, recv_counts, grid.layout.comm);
      const double *v =
        local_only ? (V.empty() ? nullptr : &V[0][0]) : in.data();
      const double scale = 1.0 / std::pow(grid.h, dim);
      AssertThrow(!local_only || V.size() == n_received,
                  dealii::ExcInternalError());
      for (unsigned int c = 0; c < dim; ++c)
        {
          AssertThrow(w[c].size() == wide.size, dealii::ExcInternalError());
          if (n_received > 0)
            with_support(delta.support(), [&](auto S) {
              spread_points<dim, decltype(S)::value>(n_received,
                                                     first_entry[c].data(),
                                                     weights_of(c, 0),
                                                     weights_of(c, 1),
                                                     dim == 3 ? weights_of(c, 2)
                                                              : nullptr,
                                                     v + c,
                                                     scale,
                                                     wide.stride[1],
                                                     wide.stride[2],
                                                     w[c].data());
            });
        }
    }

    template <int dim>
    void
    MacTransfer<dim>::copy_boundary_ghosts(const std::vector<double> &u,
                                           const int                  c,
                                           std::vector<double>       &w) const
    {
      const fluid::Layout &L = grid.layout;
      for (unsigned int d = 0; d < dim; ++d)
        for (unsigned int hi = 0; hi < 2; ++hi)
          {
            if (!(hi ? L.upper_boundary(d) : L.lower_boundary(d)))
              continue;
            // the entries both layouts store, beyond the side in direction d
            // (the upper wall's own face, c == d, is owned)
            fluid::Index3 b, e;
            for (unsigned int a = 0; a < 3; ++a)
              {
                b[a] = std::max(L.lo[a], wide.lo[a]);
                e[a] = std::min(L.lo[a] + L.ext[a], wide.lo[a] + wide.ext[a]);
              }
            if (hi)
              b[d] = std::max(b[d], L.n[d] + (int(d) == c ? 1 : 0));
            else
              e[d] = std::min(e[d], 0);
            for (int k = b[2]; k < e[2]; ++k)
              for (int j = b[1]; j < e[1]; ++j)
                for (int i = b[0]; i < e[0]; ++i)
                  w[wide.index(i, j, k)] = u[L.index(i, j, k)];
          }
    }

    template <int dim>
    void
    MacTransfer<dim>::interpolate(const std::array<std::vector<double>, 3> &u,
                                  std::vector<Tensor<1, dim>>              &U)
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
          copy_boundary_ghosts(u[c], int(c), work[c]);
          wide.exchange(work[c]);
        }
      // one rank: straight into U, in the points' own order
      U.resize(n_sent);
      values.resize(local_only ? 0 : n_received * dim);
      double *out =
        local_only ? (n_sent > 0 ? &U[0][0] : nullptr) : values.data();
      if (n_received > 0)
        for (unsigned int c = 0; c < dim; ++c)
          with_support(delta.support(), [&](auto S) {
            interpolate_points<dim, decltype(S)::value>(n_received,
                                                        first_entry[c].data(),
                                                        weights_of(c, 0),
                                                        weights_of(c, 1),
                                                        dim == 3
                                                          ? weights_of(c, 2)
                                                          : nullptr,
                                                        work[c].data(),
                                                        wide.stride[1],
                                                        wide.stride[2],
                                                        out + c);
          });
      if (local_only)
        return;
      // back to the ranks that asked, in the order they sent
      const std::vector<double> in =
        exchange(values, recv_counts, send_counts, grid.layout.comm);
      std::size_t m = 0;
      for (const auto &to_rank : sent)
        for (const std::size_t q : to_rank)
          for (unsigned int d = 0; d < dim; ++d)
            U[q][d] = in[m++];
    }

    template <int dim>
    void
    MacTransfer<dim>::spread(const std::vector<Point<dim>>      &X,
                             const std::vector<Tensor<1, dim>>  &V,
                             std::array<std::vector<double>, 3> &f)
    {
      prepare(X);
      spread(V, f);
    }

    template <int dim>
    void
    MacTransfer<dim>::interpolate(const std::array<std::vector<double>, 3> &u,
                                  const std::vector<Point<dim>>            &X,
                                  std::vector<Tensor<1, dim>>              &U)
    {
      prepare(X);
      interpolate(u, U);
    }

    template <int dim>
    long long
    MacTransfer<dim>::first_point_off_limits(const std::vector<Point<dim>> &X,
                                             double &distance_in_cells) const
    {
      // the whole stencil of every component inside the domain: half the
      // support plus the half-cell stagger plus the cell a point may sit in;
      // at a contact side a quarter cell beyond it (the stencil then stays
      // within the kernel's reach of ghosts)
      const double inside = 0.5 * delta.support() + 1.0, beyond = -0.25;
      long long    bad  = -1;
      double       dist = 0;
      for (std::size_t q = 0; q < X.size() && bad < 0; ++q)
        for (unsigned int d = 0; d < dim; ++d)
          {
            if (grid.layout.periodic[d])
              continue;
            const double lo = (X[q][d] - grid.lower[d]) / grid.h;
            const double hi = grid.layout.n[d] - lo;
            for (const auto &[m, side] :
                 {std::make_pair(lo, 2 * d), std::make_pair(hi, 2 * d + 1)})
              if (!(m >= (grid.contact[side] ? beyond : inside)))
                {
                  bad  = (long long)q;
                  dist = m;
                  break;
                }
            if (bad >= 0)
              break;
          }
      // the lowest rank with a bad point reports it
      int rank = 0;
      MPI_Comm_rank(grid.layout.comm, &rank);
      int reporter = bad >= 0 ? rank : std::numeric_limits<int>::max();
      MPI_Allreduce(
        MPI_IN_PLACE, &reporter, 1, MPI_INT, MPI_MIN, grid.layout.comm);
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
