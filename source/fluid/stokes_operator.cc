#include <ifed/fluid/navier_stokes.h>

#include <algorithm>
#include <cmath>

#include "navier_stokes_internal.h"

namespace ifed
{
  namespace fluid
  {
    using namespace internal;

    namespace
    {
      // Cubic-upwind interpolation in normalised variables (Waterson &
      // Deconinck 1995, as in IBAMR's CUI): U upwind-upwind, C upwind, D
      // downwind.
      inline double
      cui_face(const double qU, const double qC, const double qD)
      {
        const double den = qD - qU;
        if (std::abs(den) <= 1e-14 * (std::abs(qU) + std::abs(qD)) ||
            den == 0.0)
          return qC;
        const double c = (qC - qU) / den;
        double       f;
        if (c > 0.0 && c <= 2.0 / 13.0)
          f = 3.0 * c;
        else if (c > 2.0 / 13.0 && c <= 0.8)
          f = 5.0 * c / 6.0 + 1.0 / 3.0;
        else if (c > 0.8 && c <= 1.0)
          f = 1.0;
        else
          f = c;
        return qU + f * den;
      }

      template <Convection scheme>
      inline double
      face_value(const double        *q,
                 const std::ptrdiff_t a,
                 const std::ptrdiff_t b,
                 const std::ptrdiff_t s,
                 const double         V)
      {
        if (scheme == Convection::centred)
          return 0.5 * (q[a] + q[b]);
        else if (scheme == Convection::upwind)
          return V > 0 ? q[a] : q[b];
        else
          return V > 0 ? cui_face(q[a - s], q[a], q[b])
                       : cui_face(q[b + s], q[b], q[a]);
      }

      template <Convection scheme>
      void
      convect(const Layout                        &L,
              const int                            c,
              const double                         h,
              const std::array<const double *, 3> &u,
              double                              *n)
      {
        Index3 b, e;
        L.owned_range(c, b, e);
        const std::ptrdiff_t sc  = L.stride[c];
        const double        *uc  = u[c];
        const double         inv = 1.0 / h;
        for (int k = b[2]; k < e[2]; ++k)
          for (int j = b[1]; j < e[1]; ++j)
            {
              const std::size_t row = L.index(b[0], j, k);
              for (int i = 0; i < e[0] - b[0]; ++i)
                {
                  const std::ptrdiff_t id = row + i;
                  double               s  = 0;
                  for (unsigned int d = 0; d < L.dim; ++d)
                    {
                      const std::ptrdiff_t sd = L.stride[d];
                      double               Vp, Vm;
                      if (int(d) == c)
                        {
                          Vp = 0.5 * (uc[id] + uc[id + sd]);
                          Vm = 0.5 * (uc[id - sd] + uc[id]);
                        }
                      else
                        {
                          const double *ud = u[d];
                          Vp = 0.5 * (ud[id + sd] + ud[id + sd - sc]);
                          Vm = 0.5 * (ud[id] + ud[id - sc]);
                        }
                      const double qp =
                        face_value<scheme>(uc, id, id + sd, sd, Vp);
                      const double qm =
                        face_value<scheme>(uc, id - sd, id, sd, Vm);
                      s += 0.5 * (Vp + Vm) * (qp - qm);
                    }
                  n[id] = s * inv;
                }
            }
      }
    } // namespace

    template <int dim>
    void
    NavierStokes<dim>::laplacian_add(const std::vector<double> &uv,
                                     const int                  c,
                                     const double               factor,
                                     std::vector<double>       &y) const
    {
      Index3 b, e;
      grid.owned_range(c, b, e);
      const std::ptrdiff_t sy = grid.stride[1],
                           sz = dim == 3 ? grid.stride[2] : 0;
      const double  f         = factor / (h * h);
      const double *u         = uv.data();
      for (int k = b[2]; k < e[2]; ++k)
        for (int j = b[1]; j < e[1]; ++j)
          {
            const std::size_t row = grid.index(b[0], j, k);
            const double     *q   = u + row;
            double           *r   = y.data() + row;
            const int         len = e[0] - b[0];
            if (dim == 2)
              for (int i = 0; i < len; ++i)
                r[i] += f * (q[i - 1] + q[i + 1] + q[i - sy] + q[i + sy] -
                             4.0 * q[i]);
            else
              for (int i = 0; i < len; ++i)
                r[i] += f * (q[i - 1] + q[i + 1] + q[i - sy] + q[i + sy] +
                             q[i - sz] + q[i + sz] - 6.0 * q[i]);
          }
    }

    template <int dim>
    void
    NavierStokes<dim>::convection(const std::array<std::vector<double>, 3> &u,
                                  std::array<std::vector<double>, 3>       &n)
    {
      const double                        t0 = seconds();
      const std::array<const double *, 3> up{
        {u[0].data(), u[1].data(), dim == 3 ? u[2].data() : u[0].data()}};
      for (unsigned int c = 0; c < dim; ++c)
        {
          switch (prm.convection)
            {
              case Convection::none:
                std::fill(n[c].begin(), n[c].end(), 0.0);
                break;
              case Convection::centred:
                convect<Convection::centred>(grid, int(c), h, up, n[c].data());
                break;
              case Convection::upwind:
                convect<Convection::upwind>(grid, int(c), h, up, n[c].data());
                break;
              case Convection::cui:
                convect<Convection::cui>(grid, int(c), h, up, n[c].data());
                break;
            }
          helmholtz[c]->zero_fixed(n[c].data());
        }
      times.convection += seconds() - t0;
    }

    template <int dim>
    void
    NavierStokes<dim>::zero_fixed(StokesVector &v) const
    {
      for (unsigned int c = 0; c < dim; ++c)
        helmholtz[c]->zero_fixed(v.u[c].data());
    }

    template <int dim>
    void
    NavierStokes<dim>::apply_stokes(StokesVector &v,
                                    StokesVector &y,
                                    const bool    homogeneous)
    {
      if (homogeneous)
        {
          // the Stokes operator reaches one layer
          fill_velocity_ghosts(v.u, nullptr, 1);
          fill_pressure_ghosts(v.p, nullptr, 1);
        }
      else
        {
          fill_velocity_ghosts(v.u, &bv_new, 1);
          fill_pressure_ghosts(v.p, &p_planes, 1);
        }
      const double t0    = seconds();
      const double alpha = prm.density / dt, half_mu = 0.5 * prm.viscosity,
                   inv_h = 1.0 / h;
      for (unsigned int c = 0; c < dim; ++c)
        {
          Index3 b, e;
          grid.owned_range(int(c), b, e);
          const std::ptrdiff_t sc = grid.stride[c];
          const double        *u  = v.u[c].data();
          const double        *p  = v.p.data();
          double              *r  = y.u[c].data();
          for (int k = b[2]; k < e[2]; ++k)
            for (int j = b[1]; j < e[1]; ++j)
              {
                const std::size_t row = grid.index(b[0], j, k);
                for (int i = 0; i < e[0] - b[0]; ++i)
                  r[row + i] =
                    alpha * u[row + i] + (p[row + i] - p[row + i - sc]) * inv_h;
              }
          laplacian_add(v.u[c], int(c), -half_mu, y.u[c]);
          helmholtz[c]->zero_fixed(y.u[c].data());
        }
      for_each_divergence<dim>(grid,
                               v.u,
                               [&](const std::size_t id, const double div) {
                                 y.p[id] = -div * inv_h * continuity_scale;
                               });
      times.operator_apply += seconds() - t0;
    }

    template <int dim>
    void
    NavierStokes<dim>::precondition(StokesVector &r, StokesVector &z)
    {
      // 1. U* = H^{-1} r_u (V-cycles)
      double t0 = seconds();
      for (unsigned int c = 0; c < dim; ++c)
        {
          helmholtz[c]->vcycle(r.u[c].data(), z.u[c].data());
          for (unsigned int cycle = 1; cycle < prm.helmholtz_cycles; ++cycle)
            {
              helmholtz[c]->apply(z.u[c].data(), scratch.u[c].data());
              for (std::size_t m = 0; m < grid.size; ++m)
                scratch.u[c][m] = r.u[c][m] - scratch.u[c][m];
              helmholtz[c]->vcycle(scratch.u[c].data(), tmp_p.data());
              for (std::size_t m = 0; m < grid.size; ++m)
                z.u[c][m] += tmp_p[m];
            }
        }
      times.helmholtz += seconds() - t0;
      // 2. D G phi = D U* + r_p
      fill_velocity_ghosts(z.u, nullptr, 1);
      t0                 = seconds();
      const double inv_h = 1.0 / h;
      for_each_divergence<dim>(grid,
                               z.u,
                               [&](const std::size_t id, const double div) {
                                 tmp_p[id] =
                                   div * inv_h + r.p[id] / continuity_scale;
                                 scratch.p[id] = -tmp_p[id];
                               });
      if (pressure_singular)
        poisson->remove_mean(grid, scratch.p.data());
      poisson->vcycle(scratch.p.data(), phi.data());
      for (unsigned int cycle = 1; cycle < prm.poisson_cycles; ++cycle)
        {
          poisson->apply(phi.data(), z.p.data());
          for (std::size_t m = 0; m < grid.size; ++m)
            z.p[m] = scratch.p[m] - z.p[m];
          std::vector<double> dphi(grid.size);
          poisson->vcycle(z.p.data(), dphi.data());
          for (std::size_t m = 0; m < grid.size; ++m)
            phi[m] += dphi[m];
        }
      times.poisson += seconds() - t0;
      // 3. u = U* - G phi, p = rho/dt phi - mu/2 (D U* + r_p)
      fill_pressure_ghosts(phi, nullptr, 1);
      for (unsigned int c = 0; c < dim; ++c)
        {
          Index3 cb, ce;
          grid.owned_range(int(c), cb, ce);
          const std::ptrdiff_t sc = grid.stride[c];
          for (int k = cb[2]; k < ce[2]; ++k)
            for (int j = cb[1]; j < ce[1]; ++j)
              {
                const std::size_t row = grid.index(cb[0], j, k);
                for (int i = 0; i < ce[0] - cb[0]; ++i)
                  z.u[c][row + i] -= (phi[row + i] - phi[row + i - sc]) * inv_h;
              }
          helmholtz[c]->zero_fixed(z.u[c].data());
        }
      const double alpha = prm.density / dt, half_mu = 0.5 * prm.viscosity;
      for (std::size_t m = 0; m < grid.size; ++m)
        z.p[m] = alpha * phi[m] - half_mu * tmp_p[m];
    }

    template <int dim>
    double
    NavierStokes<dim>::dot(const StokesVector &a, const StokesVector &b) const
    {
      double s = grid.local_dot(-1, a.p.data(), b.p.data());
      for (unsigned int c = 0; c < dim; ++c)
        s += grid.local_dot(int(c), a.u[c].data(), b.u[c].data());
      if (grid.distributed)
        MPI_Allreduce(MPI_IN_PLACE, &s, 1, MPI_DOUBLE, MPI_SUM, grid.comm);
      return s;
    }

    template <int dim>
    void
    NavierStokes<dim>::add(StokesVector       &y,
                           const double        a,
                           const StokesVector &v) const
    {
      for (unsigned int c = 0; c < dim; ++c)
        {
          double       *yp = y.u[c].data();
          const double *xp = v.u[c].data();
          for (std::size_t m = 0; m < grid.size; ++m)
            yp[m] += a * xp[m];
        }
      double       *yp = y.p.data();
      const double *xp = v.p.data();
      for (std::size_t m = 0; m < grid.size; ++m)
        yp[m] += a * xp[m];
    }

    template <int dim>
    double
    NavierStokes<dim>::add_and_local_dot(StokesVector       &y,
                                         const double        a,
                                         const StokesVector &x,
                                         const StokesVector &z) const
    {
      // per component in the order of dot(): the pressure, then u_0, u_1, ...
      auto component =
        [&](const int c, double *yp, const double *xp, const double *zp) {
          Index3 b, e;
          grid.owned_range(c, b, e);
          double s = 0;
          for (int k = b[2]; k < e[2]; ++k)
            for (int j = b[1]; j < e[1]; ++j)
              {
                const std::size_t i0  = grid.index(b[0], j, k);
                const int         len = e[0] - b[0];
                for (int i = 0; i < len; ++i)
                  {
                    const double v = yp[i0 + i] + a * xp[i0 + i];
                    yp[i0 + i]     = v;
                    s += v * zp[i0 + i];
                  }
              }
          return s;
        };
      double s = component(-1, y.p.data(), x.p.data(), z.p.data());
      for (unsigned int c = 0; c < dim; ++c)
        s += component(int(c), y.u[c].data(), x.u[c].data(), z.u[c].data());
      return s;
    }

    template <int dim>
    void
    NavierStokes<dim>::scale_owned(StokesVector       &y,
                                   const double        a,
                                   const StokesVector &x) const
    {
      auto component = [&](const int c, double *yp, const double *xp) {
        Index3 b, e;
        grid.owned_range(c, b, e);
        for (int k = b[2]; k < e[2]; ++k)
          for (int j = b[1]; j < e[1]; ++j)
            {
              const std::size_t i0  = grid.index(b[0], j, k);
              const int         len = e[0] - b[0];
              for (int i = 0; i < len; ++i)
                yp[i0 + i] = a * xp[i0 + i];
            }
      };
      component(-1, y.p.data(), x.p.data());
      for (unsigned int c = 0; c < dim; ++c)
        component(int(c), y.u[c].data(), x.u[c].data());
    }

#define IFED_INSTANTIATE(dim)                                                 \
  template void NavierStokes<dim>::laplacian_add(                             \
    const std::vector<double> &uv,                                            \
    const int                  c,                                             \
    const double               factor,                                        \
    std::vector<double>       &y) const;                                            \
  template void NavierStokes<dim>::convection(                                \
    const std::array<std::vector<double>, 3> &u,                              \
    std::array<std::vector<double>, 3>       &n);                                   \
  template void   NavierStokes<dim>::zero_fixed(StokesVector &v) const;       \
  template void   NavierStokes<dim>::apply_stokes(StokesVector &v,            \
                                                StokesVector &y,            \
                                                const bool    homogeneous);    \
  template void   NavierStokes<dim>::precondition(StokesVector &r,            \
                                                StokesVector &z);           \
  template double NavierStokes<dim>::dot(const StokesVector &a,               \
                                         const StokesVector &b) const;        \
  template void   NavierStokes<dim>::add(StokesVector       &y,               \
                                       const double        a,               \
                                       const StokesVector &v) const;        \
  template double NavierStokes<dim>::add_and_local_dot(StokesVector       &y, \
                                                       const double        a, \
                                                       const StokesVector &x, \
                                                       const StokesVector &z) \
    const;                                                                    \
  template void NavierStokes<dim>::scale_owned(StokesVector       &y,         \
                                               const double        a,         \
                                               const StokesVector &x) const;

    IFED_INSTANTIATE(2)
    IFED_INSTANTIATE(3)
#undef IFED_INSTANTIATE
  } // namespace fluid
} // namespace ifed
