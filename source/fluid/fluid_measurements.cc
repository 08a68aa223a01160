#include <ifed/base/exceptions.h>
#include <ifed/base/strings.h>
#include <ifed/fluid/navier_stokes.h>

#include <algorithm>
#include <cmath>

#include "navier_stokes_internal.h"

namespace ifed
{
  namespace fluid
  {
    using namespace internal;

    template <int dim>
    double
    NavierStokes<dim>::relative_divergence() const
    {
      return relative_divergence(max_velocity());
    }

    template <int dim>
    double
    NavierStokes<dim>::relative_divergence(const double umax) const
    {
      // x has its ghosts filled at the end of each step
      double m = 0;
      for_each_divergence<dim>(
        grid, x.u, [&](const std::size_t id, const double div) {
          const double v = std::abs(div / h - source[id] - scene_source[id]);
          m              = std::isfinite(v) ? std::max(m, v) : HUGE_VAL;
        });
      MPI_Allreduce(MPI_IN_PLACE, &m, 1, MPI_DOUBLE, MPI_MAX, comm);
      return umax > 0 ? m * h / umax : m;
    }

    template <int dim>
    bool
    NavierStokes<dim>::owns_point(const std::array<double, 3> &q) const
    {
      bool mine = true;
      for (unsigned int d = 0; d < dim; ++d)
        {
          int cell = int(std::floor((q[d] - prm.lower[d]) / h));
          cell     = std::min(std::max(cell, 0), grid.n[d] - 1);
          mine     = mine && cell >= grid.begin[d] && cell < grid.end[d];
        }
      return mine;
    }

    template <int dim>
    double
    NavierStokes<dim>::interpolate_at(const std::vector<double>   &a,
                                      const int                    c,
                                      const std::array<double, 3> &q) const
    {
      int    i0[3] = {0, 0, 0};
      double w[3]  = {0, 0, 0};
      for (unsigned int d = 0; d < dim; ++d)
        {
          const double s =
            (q[d] - prm.lower[d]) / h - (int(d) == c ? 0.0 : 0.5);
          // stay inside the stored band (points outside the box are clamped)
          i0[d] = std::min(std::max(int(std::floor(s)), grid.lo[d]),
                           grid.lo[d] + grid.ext[d] - 2);
          w[d]  = std::min(std::max(s - i0[d], 0.0), 1.0);
        }
      double s = 0;
      for (int kk = 0; kk < (dim == 3 ? 2 : 1); ++kk)
        for (int jj = 0; jj < 2; ++jj)
          for (int ii = 0; ii < 2; ++ii)
            {
              const double wt = (ii ? w[0] : 1 - w[0]) *
                                (jj ? w[1] : 1 - w[1]) *
                                (dim == 3 ? (kk ? w[2] : 1 - w[2]) : 1.0);
              s += wt * a[grid.index(i0[0] + ii, i0[1] + jj, i0[2] + kk)];
            }
      return s;
    }

    template <int dim>
    std::array<double, 4>
    NavierStokes<dim>::probe(const std::array<double, 3> &q) const
    {
      std::array<double, 4> v{{0, 0, 0, 0}};
      if (owns_point(q))
        for (int c = -1; c < dim; ++c)
          v[c + 1] = interpolate_at(c < 0 ? x.p : x.u[c], c, q);
      MPI_Allreduce(MPI_IN_PLACE, v.data(), 4, MPI_DOUBLE, MPI_SUM, comm);
      return v;
    }

    template <int dim>
    std::vector<double>
    NavierStokes<dim>::meter_flows() const
    {
      std::vector<double> Q(meters.size(), 0.0);
      for (std::size_t m = 0; m < meters.size(); ++m)
        {
          const auto &X = meters[m].points();
          const auto &w = meters[m].weighted_normals();
          for (std::size_t q = 0; q < X.size(); ++q)
            if (owns_point(X[q]))
              for (unsigned int c = 0; c < dim; ++c)
                Q[m] += w[q][c] * interpolate_at(x.u[c], int(c), X[q]);
        }
      MPI_Allreduce(
        MPI_IN_PLACE, Q.data(), int(Q.size()), MPI_DOUBLE, MPI_SUM, comm);
      return Q;
    }

    template <int dim>
    double
    NavierStokes<dim>::flux(const std::string &name) const
    {
      return flux_of(x.u, name);
    }

    template <int dim>
    double
    NavierStokes<dim>::flux_of(const std::array<std::vector<double>, 3> &u,
                               const std::string &name) const
    {
      int side = side_index(name, dim), region = -1;
      for (unsigned int r = 0; r < prm.regions.size(); ++r)
        if (prm.regions[r].name == name)
          {
            region = int(r);
            side   = int(prm.regions[r].side);
          }
      require(side >= 0, "Fluid: no open region or side named <" + name + ">");
      const unsigned int d = side / 2, hi = side % 2;
      double             s = 0;
      if (hi ? grid.upper_boundary(d) : grid.lower_boundary(d))
        {
          Index3 b, e;
          grid.owned_range(int(d), b, e);
          b[d] = hi ? grid.n[d] : 0;
          e[d] = b[d] + 1;
          for (int k = b[2]; k < e[2]; ++k)
            for (int j = b[1]; j < e[1]; ++j)
              for (int i = b[0]; i < e[0]; ++i)
                {
                  const auto q = position(int(d), i, j, k);
                  if (region >= 0 && !prm.regions[region].contains(q, dim))
                    continue;
                  s += u[d][grid.index(i, j, k)] * (hi ? 1.0 : -1.0);
                }
        }
      MPI_Allreduce(MPI_IN_PLACE, &s, 1, MPI_DOUBLE, MPI_SUM, comm);
      return s * std::pow(h, dim - 1);
    }

    template <int dim>
    void
    NavierStokes<dim>::errors(double &u_l2,
                              double &u_linf,
                              double &p_l2,
                              double &p_linf,
                              double *u_l1,
                              double *p_l1) const
    {
      u_l2 = u_linf = p_l2 = p_linf = 0;
      const double cell_volume      = std::pow(h, dim);
      double       s[4]  = {0, 0, 0, 0}; // u l2^2, u linf, p l2^2, p linf
      double       l1[2] = {0, 0};       // u, p
      std::unique_ptr<dealii::FunctionParser<dim>> eu;
      if (!trim(prm.exact_velocity).empty())
        {
          eu = make_function(prm.exact_velocity,
                             dim,
                             "Fluid/Exact solution/Velocity");
          eu->set_time(t);
        }
      for (unsigned int c = 0; c < dim && eu; ++c)
        {
          Index3 b, e;
          grid.owned_range(int(c), b, e);
          for (int k = b[2]; k < e[2]; ++k)
            for (int j = b[1]; j < e[1]; ++j)
              for (int i = b[0]; i < e[0]; ++i)
                {
                  const double err = x.u[c][grid.index(i, j, k)] -
                                     eu->value(point(int(c), i, j, k), c);
                  s[0] += err * err * cell_volume;
                  s[1] = std::max(s[1], std::abs(err));
                  l1[0] += std::abs(err) * cell_volume;
                }
        }
      if (!trim(prm.exact_pressure).empty())
        {
          auto ep = make_function(prm.exact_pressure,
                                  1,
                                  "Fluid/Exact solution/Pressure");
          ep->set_time(t - 0.5 * dt); // p is at t^{n+1/2}
          Index3 b, e;
          grid.owned_range(-1, b, e);
          std::vector<double> diff;
          double              mean[2] = {0, 0};
          for (int k = b[2]; k < e[2]; ++k)
            for (int j = b[1]; j < e[1]; ++j)
              for (int i = b[0]; i < e[0]; ++i)
                {
                  diff.push_back(x.p[grid.index(i, j, k)] -
                                 ep->value(point(-1, i, j, k)));
                  mean[0] += diff.back();
                  mean[1] += 1;
                }
          MPI_Allreduce(MPI_IN_PLACE, mean, 2, MPI_DOUBLE, MPI_SUM, comm);
          const double shift = pressure_singular ? mean[0] / mean[1] : 0.0;
          for (const double d : diff)
            {
              s[2] += (d - shift) * (d - shift) * cell_volume;
              s[3] = std::max(s[3], std::abs(d - shift));
              l1[1] += std::abs(d - shift) * cell_volume;
            }
        }
      double sum[2] = {s[0], s[2]}, mx[2] = {s[1], s[3]};
      MPI_Allreduce(MPI_IN_PLACE, sum, 2, MPI_DOUBLE, MPI_SUM, comm);
      MPI_Allreduce(MPI_IN_PLACE, mx, 2, MPI_DOUBLE, MPI_MAX, comm);
      u_l2   = std::sqrt(sum[0]);
      u_linf = mx[0];
      p_l2   = std::sqrt(sum[1]);
      p_linf = mx[1];
      MPI_Allreduce(MPI_IN_PLACE, l1, 2, MPI_DOUBLE, MPI_SUM, comm);
      if (u_l1)
        *u_l1 = l1[0];
      if (p_l1)
        *p_l1 = l1[1];
    }

    template <int dim>
    double
    NavierStokes<dim>::kinetic_energy() const
    {
      double s = 0;
      for (unsigned int c = 0; c < dim; ++c)
        s += grid.local_dot(int(c), x.u[c].data(), x.u[c].data());
      MPI_Allreduce(MPI_IN_PLACE, &s, 1, MPI_DOUBLE, MPI_SUM, comm);
      return 0.5 * prm.density * s * std::pow(h, dim);
    }

#define IFED_INSTANTIATE(dim)                                                  \
  template double NavierStokes<dim>::relative_divergence() const;              \
  template double NavierStokes<dim>::relative_divergence(const double umax)    \
    const;                                                                     \
  template bool NavierStokes<dim>::owns_point(const std::array<double, 3> &q)  \
    const;                                                                     \
  template double NavierStokes<dim>::interpolate_at(                           \
    const std::vector<double> &a, const int c, const std::array<double, 3> &q) \
    const;                                                                     \
  template std::array<double, 4> NavierStokes<dim>::probe(                     \
    const std::array<double, 3> &q) const;                                     \
  template std::vector<double> NavierStokes<dim>::meter_flows() const;         \
  template double NavierStokes<dim>::flux(const std::string &name) const;      \
  template double NavierStokes<dim>::flux_of(                                  \
    const std::array<std::vector<double>, 3> &u, const std::string &name)      \
    const;                                                                     \
  template void   NavierStokes<dim>::errors(double &u_l2,                      \
                                          double &u_linf,                    \
                                          double &p_l2,                      \
                                          double &p_linf,                    \
                                          double *u_l1,                      \
                                          double *p_l1) const;               \
  template double NavierStokes<dim>::kinetic_energy() const;

    IFED_INSTANTIATE(2)
    IFED_INSTANTIATE(3)
#undef IFED_INSTANTIATE
  } // namespace fluid
} // namespace ifed
